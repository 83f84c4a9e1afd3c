"""``python -m tlsim.vitlr.evaluate``: the paper's metrics of a trained ViTLR on a split.

    python -m tlsim.vitlr.evaluate --model models/vitlr3 --data data/stld --split test \\
        --json out/eval/vitlr3.json [--compare models/vitlr1 models/vitlr5] [--threads 2]

Writes the JSON (keys ``map50, precision, recall, f1, by_distance {0-20, 20-50, 50-100},
by_scenario {occluded, truncated, blurred, small, flicker}, n_frames, n_images``, plus ``ap``,
``by_range {0-100, 100-inf}``, ``by_condition``, ``errors`` (the cause of each miss and false
positive, :mod:`tlsim.vitlr.analysis`), ``fps`` ...), a markdown table next to it
(``.md``) and PNG plots in the style of the paper's figures 5-7 (``_fig5_frames.png``,
``_fig6_distance.png``, ``_fig7_scenario.png``); ``--lights CSV`` adds one row per labelled
light (:func:`tlsim.vitlr.analysis.light_rows`). ``--compare`` evaluates more models on the
same frames; they appear in the table and plots, and the models' frame counts form the frames
sweep (figure 5). The outputs are written by :mod:`tlsim.vitlr.report`.

Every frame of every clip of the split is evaluated; at a clip's start the missing past frames
are the first frame repeated (as a runtime does at start-up), so models with any n see the same
frames. The backbone runs once per frame and its output is reused by the n windows that hold
the frame, as on the vehicle. Metrics are defined in :mod:`tlsim.vitlr.metrics`.

This runs the float torch model. The deployed runtimes (``--backend onnx`` or ``rknn``, the INT8
simulator) are evaluated by ``python -m tlsim.deploy.evaluate``, which takes the same options.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.vitlr.analysis import error_report
from tlsim.vitlr.data import FLAGS, TargetPolicy, frame_window, load_frame, make_targets, read_clips
from tlsim.vitlr.metrics import ImageRecord, breakdowns, evaluate
from tlsim.vitlr.postprocess import Letterbox, decode, to_input
from tlsim.vitlr.report import light_table, markdown, to_json, write_lights_csv, write_report

#: ``evaluator(args, model, model_dir, clips, policy) -> (result dict, records)``: how :func:`run`
#: evaluates one model (:func:`torch_evaluator` here; the deployed backends in tlsim.deploy.evaluate).
Evaluator = Callable[[argparse.Namespace, object, str, list, TargetPolicy], tuple[dict, list]]


def predict_clip(model, clip, batch: int = 8, score_threshold: float = 0.01, max_dets: int = 100):
    """Detections (source pixels) for every frame of ``clip``: a list of ``Detections``.

    The backbone runs once per frame (``batch`` frames at a time); the temporal head reads the
    cached features of each frame's window.
    """
    import torch  # lazy: torch takes about 3 s to import; the CLI's --help and the report need none of it

    cfg = model.cfg
    lb = Letterbox.fit(clip.width, clip.height, cfg.input_w, cfg.input_h)
    feats = []
    with torch.no_grad():
        for i in range(0, len(clip.frames), batch):
            imgs = np.stack([load_frame(clip, k, lb) for k in range(i, min(i + batch, len(clip.frames)))])
            feats.append(model.backbone(torch.from_numpy(to_input(imgs))))
        feats = torch.cat(feats) if feats else torch.zeros(0)
        dets = []
        for i in range(0, len(clip.frames), batch):
            ts = range(i, min(i + batch, len(clip.frames)))
            windows = torch.stack([feats[frame_window(t, cfg.frames, cfg.frame_stride)] for t in ts])
            boxes, logits = model.temporal_head(windows)
            for b, l in zip(boxes.numpy(), logits.numpy()):
                dets.append(decode(b, l, lb, score_threshold, max_dets, cfg.nms_iou))
    return dets


def evaluate_predictions(predict, cfg, clips, policy, progress_desc: str | None) -> tuple[dict, list]:
    """``predict(clip)`` on every clip, then the metrics and breakdowns -> (result dict, records).

    ``cfg`` is the model's :class:`~tlsim.vitlr.config.VitlrConfig`; ``progress_desc`` labels a
    progress bar (None: no bar).
    """
    it = clips
    if progress_desc:
        from tqdm import tqdm  # lazy: only a terminal run shows the bar

        it = tqdm(clips, desc=progress_desc, unit="clip", leave=False)
    dets = [predict(c) for c in it]
    records = image_records(clips, dets, policy, cfg.state_set)
    res = evaluate(records, cfg.num_states, state_names=cfg.states)
    res.update(breakdowns(records, cfg.num_states, cfg.states))
    if res["score_threshold"] is not None:
        res["errors"] = error_report(records, cfg.num_states, cfg.states, res["score_threshold"])
    res["n_frames"] = cfg.frames
    res["nms_iou"] = cfg.nms_iou
    return res, records


def image_records(clips, detections, policy, state_set: str, start_id: int = 0):
    """Join ground truth (after ``policy``) and detections into metric records, one per frame."""
    records = []
    k = start_id
    for clip, dets in zip(clips, detections):
        for frame, det in zip(clip.frames, dets):
            tg = make_targets(frame, policy, state_set)
            attrs = {"distance_m": frame.distance_m[tg.index]}
            attrs.update({f: frame.flags[f][tg.index] for f in FLAGS})
            records.append(
                ImageRecord(
                    k, tg.boxes, tg.labels, tg.ignore, det.boxes, det.states, det.scores, attrs, clip.conditions
                )
            )
            k += 1
    return records


def evaluate_model(model, clips, policy, batch: int = 8, progress: bool = False) -> tuple[dict, list]:
    """Overall metrics and breakdowns of ``model`` on ``clips`` -> (result dict, records)."""
    return evaluate_predictions(
        lambda c: predict_clip(model, c, batch=batch),
        model.cfg,
        clips,
        policy,
        f"eval {model.cfg.name}" if progress else None,
    )


def measure_fps(model, threads: int | None = None, iters: int = 10) -> dict:
    """Torch CPU frames per second at batch 1: ``torch_full`` runs the backbone on all n frames
    plus the head; ``torch_streaming`` runs it on the new frame only (others cached)."""
    import torch  # lazy: see predict_clip

    if threads:
        torch.set_num_threads(threads)
    cfg = model.cfg
    x = torch.rand(1, cfg.frames, 3, cfg.input_h, cfg.input_w)
    with torch.no_grad():
        feats = [model.backbone(x[:, 0]) for _ in range(cfg.frames)]
        for _ in range(2):
            model(x)
        t0 = time.perf_counter()
        for _ in range(iters):
            model(x)
        full = (time.perf_counter() - t0) / iters
        t0 = time.perf_counter()
        for _ in range(iters):
            feats = feats[1:] + [model.backbone(x[:, -1])]
            model.temporal_head(feats)
        stream = (time.perf_counter() - t0) / iters
    return {
        "torch_full": 1.0 / full,
        "torch_streaming": 1.0 / stream,
        "threads": torch.get_num_threads(),
        "input": f"{cfg.input_w}x{cfg.input_h}",
        "device": "cpu",
    }


def frames_sweep(
    model_dirs: Sequence[str], data: str, split: str = "test", data_format: str = "stld", max_clips: int = 0
) -> dict[str, dict]:
    """Evaluate several models (e.g. ViTLR-1, -3, -5, -7) on the same frames -> name -> JSON dict."""
    from tlsim.vitlr.model import load_model_dir  # lazy: the model module carries torch (see predict_clip)

    clips = read_clips(data, split, data_format)
    if max_clips:
        clips = clips[:max_clips]
    out = {}
    for d in model_dirs:
        model, meta = load_model_dir(d)
        policy = TargetPolicy(**meta.get("policy", {}))
        res, _ = evaluate_model(model, clips, policy)
        out[model.cfg.name] = to_json(res, model.cfg.name, split, None)
    return out


# -- CLI -------------------------------------------------------------------------------------------


#: The runtimes ``--backend`` names; all but torch are evaluated by tlsim.deploy.evaluate.
BACKENDS = ("torch", "onnx", "rknn")


def build_parser(
    prog: str = "python -m tlsim.vitlr.evaluate",
    description: str = __doc__,
    backend_help: str = "runtime: torch (batched); onnx and rknn (the INT8 simulator) run with "
    "python -m tlsim.deploy.evaluate",
) -> argparse.ArgumentParser:
    """The CLI (of this module and, with its own ``prog`` and texts, of tlsim.deploy.evaluate)."""
    p = argparse.ArgumentParser(
        prog=prog, description=description, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--model", required=True, help="model folder (weights.pt + config.json), e.g. models/vitlr3")
    p.add_argument("--data", required=True, help="dataset folder (STLD) or DTLD folder/label file")
    p.add_argument("--data-format", default="stld", choices=("stld", "dtld"), help="dataset format (default stld)")
    p.add_argument("--split", default="test", choices=("train", "val", "test"), help="split to evaluate (default test)")
    p.add_argument(
        "--json", required=True, metavar="PATH", help="write the metrics JSON here (report files next to it)"
    )
    p.add_argument(
        "--compare", nargs="*", default=[], metavar="MODEL", help="more model folders for the table and plots"
    )
    p.add_argument("--backend", default="torch", choices=BACKENDS, help=f"{backend_help} (default torch)")
    p.add_argument("--threads", type=int, default=2, help="torch CPU threads (default 2)")
    p.add_argument("--batch", type=int, default=8, help="frames per backbone/head batch (default 8)")
    p.add_argument("--max-clips", type=int, default=0, help="evaluate only the first N clips of the split (0 = all)")
    p.add_argument(
        "--camera",
        default=None,
        metavar="NAME",
        help="evaluate only the clips of this rig camera (wide, tele; default every clip of the split)",
    )
    p.add_argument("--min-visibility", type=float, default=None, help="override the model's target policy visibility")
    p.add_argument(
        "--nms-iou",
        type=float,
        default=None,
        metavar="IOU",
        help="override the model's same-state NMS IoU (0 = off; models/<name>/config.json's nms_iou)",
    )
    p.add_argument("--no-fps", action="store_true", help="skip the FPS measurement")
    p.add_argument("--no-report", action="store_true", help="write only the JSON (no markdown, no plots)")
    p.add_argument(
        "--lights",
        default="",
        metavar="CSV",
        help="also write one row per labelled light of --model: its clip, frame, distance, flags and "
        "what happened to it at the best-F1 threshold (cause, best overlap and scores)",
    )
    return p


def torch_evaluator(args, model, model_dir, clips, policy) -> tuple[dict, list]:
    """The float torch model, ``--batch`` frames per backbone and head call."""
    return evaluate_model(model, clips, policy, batch=args.batch, progress=sys.stderr.isatty())


def evaluate_models(args, clips, evaluator: Evaluator) -> tuple[dict[str, dict], list | None]:
    """``--model`` and every ``--compare`` model on ``clips`` -> (name -> evaluation JSON, the
    ``--lights`` rows of ``--model`` or None)."""
    from tlsim.vitlr.model import load_model_dir  # lazy: see frames_sweep

    results = {}
    lights_rows = None
    for i, d in enumerate([args.model] + list(args.compare)):
        model, meta = load_model_dir(d)
        policy = TargetPolicy(**meta.get("policy", {}))
        if args.min_visibility is not None:
            policy = dataclasses.replace(policy, min_visibility=args.min_visibility)
        if args.nms_iou is not None:
            model.cfg = dataclasses.replace(model.cfg, nms_iou=args.nms_iou)
        res, records = evaluator(args, model, d, clips, policy)
        if i == 0 and args.lights:
            lights_rows = light_table(clips, records, res, model.cfg)
        fps = None if args.no_fps else measure_fps(model, args.threads)
        name = model.cfg.name if model.cfg.name not in results else f"{model.cfg.name}:{d}"
        results[name] = to_json(res, name, args.split, fps)
    return results, lights_rows


def run(args: argparse.Namespace, evaluator: Evaluator = torch_evaluator) -> int:
    """The CLI's work for parsed ``args``, each model evaluated by ``evaluator`` -> exit status."""
    try:
        import torch  # lazy: see predict_clip

        if args.threads < 1:
            raise TlsimError(f"--threads {args.threads} is not positive", "pass --threads 1 or more")
        torch.set_num_threads(args.threads)
        clips = read_clips(args.data, args.split, args.data_format)
        if args.camera is not None:
            cameras = sorted({c.camera for c in clips})
            clips = [c for c in clips if c.camera == args.camera]
            if not clips:
                raise TlsimError(
                    f"split '{args.split}' of {args.data} has no clips of camera '{args.camera}' (it has {cameras})",
                    "render the dataset with --cameras rig, or pass one of its cameras",
                )
        if args.max_clips:
            clips = clips[: args.max_clips]
        if not clips:
            raise TlsimError(f"split '{args.split}' of {args.data} has no clips", "check the dataset's splits.json")
        results, lights_rows = evaluate_models(args, clips, evaluator)
        main_name = next(iter(results))
        out = dict(results[main_name])
        if len(results) > 1:
            out["compare"] = {k: v for k, v in results.items() if k != main_name}
        json_path = Path(args.json)
        atomic_write_text(json_path, json.dumps(out, indent=1) + "\n")
        if not args.no_report:
            write_report(results, json_path)
        if lights_rows is not None:
            write_lights_csv(Path(args.lights), lights_rows)
        print(markdown(results))
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.backend != "torch":
        err = TlsimError(
            f"--backend {args.backend} is a deployed runtime, not evaluated here",
            "run python -m tlsim.deploy.evaluate with the same options",
        )
        print(f"error: {err}", file=sys.stderr)
        return 2
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
