"""``python -m tlsim.perception.evaluate``: the paper's metrics of a trained ViTLR on a split.

    python -m tlsim.perception.evaluate --model models/vitlr3 --data data/stld --split test \\
        --json out/eval/vitlr3.json [--compare models/vitlr1 models/vitlr5] [--threads 2]

Writes the JSON (keys ``map50, precision, recall, f1, by_distance {0-20, 20-50, 50-100},
by_scenario {occluded, truncated, blurred, small, flicker}, n_frames, n_images``, plus ``ap``,
``by_range {0-100, 100-inf}``, ``by_condition``, ``errors`` (the cause of each miss and false
positive, :mod:`tlsim.perception.errors`), ``fps`` ...), a markdown table next to it
(``.md``) and PNG plots in the style of the paper's figures 5-7 (``_fig5_frames.png``,
``_fig6_distance.png``, ``_fig7_scenario.png``); ``--lights CSV`` adds one row per labelled
light (:func:`tlsim.perception.errors.light_rows`). ``--compare`` evaluates more models on the
same frames; they appear in the table and plots, and the models' frame counts form the frames
sweep (figure 5).

Every frame of every clip of the split is evaluated; at a clip's start the missing past frames
are the first frame repeated (as a runtime does at start-up), so models with any n see the same
frames. The backbone runs once per frame and its output is reused by the n windows that hold
the frame, as on the vehicle. Metrics are defined in :mod:`tlsim.perception.metrics`.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Sequence

import numpy as np

from tlsim.errors import TlsimError

# Lazy imports of torch and the model keep ``--help`` fast.


def predict_clip(model, clip, batch: int = 8, score_threshold: float = 0.01, max_dets: int = 100):
    """Detections (source pixels) for every frame of ``clip``: a list of ``Detections``.

    The backbone runs once per frame (``batch`` frames at a time); the temporal head reads the
    cached features of each frame's window.
    """
    import torch

    from tlsim.perception.data import frame_window, load_frame
    from tlsim.perception.postprocess import Letterbox, decode, to_input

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


def predict_clip_stream(stream, clip) -> list:
    """Detections for every frame of ``clip`` from a :class:`tlsim.perception.runtime.StreamingVitlr`
    (any backend), fed one frame at a time as on the vehicle."""
    from tlsim.perception.data import load_image

    stream.reset()
    return [stream.push(load_image(f.path, clip.image_format)) for f in clip.frames]


def evaluate_stream(stream, clips, policy, progress: bool = False) -> tuple[dict, list]:
    """Like :func:`evaluate_model`, through a streaming runtime (torch, onnx or rknn backend)."""
    return _evaluate(lambda c: predict_clip_stream(stream, c), stream.cfg, clips, policy,
                     f"eval {stream.cfg.name} ({stream.backend.name})" if progress else None)


def _evaluate(predict, cfg, clips, policy, progress_desc: str | None) -> tuple[dict, list]:
    """``predict(clip)`` on every clip, then the metrics and breakdowns -> (result dict, records)."""
    from tlsim.perception.errors import error_report
    from tlsim.perception.metrics import breakdowns, evaluate

    it = clips
    if progress_desc:
        from tqdm import tqdm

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
    from tlsim.perception.data import FLAGS, make_targets
    from tlsim.perception.metrics import ImageRecord

    records = []
    k = start_id
    for clip, dets in zip(clips, detections):
        for frame, det in zip(clip.frames, dets):
            tg = make_targets(frame, policy, state_set)
            attrs = {"distance_m": frame.distance_m[tg.index]}
            attrs.update({f: frame.flags[f][tg.index] for f in FLAGS})
            records.append(ImageRecord(k, tg.boxes, tg.labels, tg.ignore, det.boxes, det.states, det.scores,
                                       attrs, clip.conditions))
            k += 1
    return records


def evaluate_model(model, clips, policy, batch: int = 8, progress: bool = False) -> tuple[dict, list]:
    """Overall metrics and breakdowns of ``model`` on ``clips`` -> (result dict, records)."""
    return _evaluate(lambda c: predict_clip(model, c, batch=batch), model.cfg, clips, policy,
                     f"eval {model.cfg.name}" if progress else None)


def measure_fps(model, threads: int | None = None, iters: int = 10) -> dict:
    """Torch CPU frames per second at batch 1: ``torch_full`` runs the backbone on all n frames
    plus the head; ``torch_streaming`` runs it on the new frame only (others cached)."""
    import torch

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
    return {"torch_full": 1.0 / full, "torch_streaming": 1.0 / stream, "threads": torch.get_num_threads(),
            "input": f"{cfg.input_w}x{cfg.input_h}", "device": "cpu"}


# -- report ----------------------------------------------------------------------------------------


def light_table(clips, records, res: dict, cfg) -> list[dict]:
    """Rows of :func:`tlsim.perception.errors.light_rows` at the result's best-F1 threshold, each
    led by its ``clip`` id and ``frame`` index (records numbered from 0 by :func:`image_records`)."""
    from tlsim.perception.errors import light_rows

    where = [(c.clip_id, t) for c in clips for t in range(len(c.frames))]
    thr = res["score_threshold"] if res["score_threshold"] is not None else 1.0
    rows = light_rows(records, cfg.num_states, cfg.states, thr)
    for r in rows:
        r["clip"], r["frame"] = where[r["image_id"]]
    return rows


def write_lights_csv(path: Path, rows: list[dict]) -> None:
    """``rows`` of :func:`light_table` as CSV (atomic write)."""
    import csv
    import io

    from tlsim.fsutil import atomic_write_text
    from tlsim.perception.errors import LIGHT_COLUMNS

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["clip", "frame", *LIGHT_COLUMNS], lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def _summary(res: dict) -> dict:
    keys = ("map50", "precision", "recall", "f1", "n_gt", "n_images")
    return {k: res.get(k) for k in keys}


def to_json(res: dict, name: str, split: str, fps: dict | None) -> dict:
    """The evaluation JSON of one model (see module doc)."""
    out = {
        "model": name, "split": split,
        "map50": res["map50"], "precision": res["precision"], "recall": res["recall"], "f1": res["f1"],
        "score_threshold": res["score_threshold"], "ap": res["ap"],
        "by_distance": {k: _summary(v) for k, v in res["by_distance"].items()},
        "by_range": {k: _summary(v) for k, v in res["by_range"].items()},
        "by_scenario": {k: _summary(v) for k, v in res["by_scenario"].items()},
        "by_condition": {k: _summary(v) for k, v in res["by_condition"].items()},
        "n_frames": res["n_frames"], "n_images": res["n_images"], "n_gt": res["n_gt"],
        "nms_iou": res.get("nms_iou", 0.0),
    }
    if "errors" in res:
        out["errors"] = res["errors"]
    if fps is not None:
        out["fps"] = fps
    return out


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.2f}"


def markdown(results: dict[str, dict]) -> str:
    """Markdown tables (percent) for one or more models' evaluation JSONs."""
    lines = ["| model | frames | mAP@0.5 | precision | recall | F1 | FPS (torch, full / streaming) | images |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for name, r in results.items():
        fps = r.get("fps")
        f = f"{fps['torch_full']:.1f} / {fps['torch_streaming']:.1f}" if fps else "-"
        lines.append(f"| {name} | {r['n_frames']} | {_pct(r['map50'])} | {_pct(r['precision'])} | {_pct(r['recall'])} "
                     f"| {_pct(r['f1'])} | {f} | {r['n_images']} |")
    for title, key in (("Target distance [m]", "by_distance"), ("Range [m]", "by_range"),
                       ("Complex scenarios", "by_scenario"), ("Conditions", "by_condition")):
        if not all(key in r for r in results.values()):  # JSONs written before the group existed
            continue
        groups = list(next(iter(results.values()))[key])
        lines += ["", f"**{title}** (mAP@0.5 / F1, %; lights in the subset)", "",
                  "| model | " + " | ".join(groups) + " |", "| --- |" + " --- |" * len(groups)]
        for name, r in results.items():
            cells = [f"{_pct(r[key][g]['map50'])} / {_pct(r[key][g]['f1'])} ({r[key][g]['n_gt']})" for g in groups]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += error_tables(results)
    ap_names = list(next(iter(results.values()))["ap"])
    lines += ["", "**AP per state** (%)", "", "| model | " + " | ".join(ap_names) + " |",
              "| --- |" + " --- |" * len(ap_names)]
    for name, r in results.items():
        lines.append(f"| {name} | " + " | ".join(_pct(r["ap"][s]) for s in ap_names) + " |")
    return "\n".join(lines) + "\n"


def error_tables(results: dict[str, dict]) -> list[str]:
    """Markdown lines: the causes of misses and false positives (:mod:`tlsim.perception.errors`)
    per model, overall and per distance bin, then each model's state confusion."""
    from tlsim.perception.errors import FP_CAUSES, GT_CAUSES

    with_errors = {n: r["errors"] for n, r in results.items() if r.get("errors")}
    if not with_errors:
        return []
    lines = ["", "**Errors at the best-F1 threshold** (lights: correct / wrong state / right state under the threshold / badly boxed / missed; "
             "false positives: duplicate / wrong state / badly boxed / background)", "",
             "| model | subset | threshold | lights | " + " | ".join(GT_CAUSES) + " | false pos. | "
             + " | ".join(FP_CAUSES) + " |", "| --- |" + " --- |" * (4 + len(GT_CAUSES) + len(FP_CAUSES))]
    for name, e in with_errors.items():
        subsets = [("all", e["all"])] + [(k, v) for g in ("by_distance", "by_range") for k, v in e.get(g, {}).items()]
        for sub, c in subsets:
            lines.append(f"| {name} | {sub} | {e['threshold']:.3f} | {c['n_gt']} | "
                         + " | ".join(str(c["gt"][k]) for k in GT_CAUSES) + f" | {c['n_fp']} | "
                         + " | ".join(str(c["fp"][k]) for k in FP_CAUSES) + " |")
    for name, e in with_errors.items():
        table = e["all"].get("confusion")
        if not table:
            continue
        states = list(table)
        lines += ["", f"**State confusion, {name}** (rows: true state; columns: the state of the best "
                  "detection at IoU >= 0.5)", "", "| true \\ predicted | " + " | ".join(states) + " |",
                  "| --- |" + " --- |" * len(states)]
        lines += [f"| {t} | " + " | ".join(str(table[t][p]) for p in states) + " |" for t in states]
    return lines


_METRICS = (("map50", "mAP"), ("precision", "Precision"), ("recall", "Recall"), ("f1", "F1"))


def plot_groups(results: dict[str, dict], key: str, title: str, path: Path) -> None:
    """Grouped bars (one panel per metric, groups = subsets, bars = models), like Figs 6-7."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = list(next(iter(results.values()))[key])
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), sharey=True)
    width = 0.8 / max(1, len(results))
    for ax, (m, label) in zip(axes, _METRICS):
        for j, (name, r) in enumerate(results.items()):
            vals = [100 * (r[key][g][m] or 0.0) for g in groups]
            ax.bar(np.arange(len(groups)) + (j - (len(results) - 1) / 2) * width, vals, width, label=name)
        ax.set_xticks(np.arange(len(groups)), groups, rotation=20)
        ax.set_title(label)
        ax.set_ylim(0, 100)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("%")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="upper right", ncol=len(results), frameon=False)
    fig.suptitle(title, x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    _save_fig(fig, path)
    plt.close(fig)


def plot_frames_sweep(results: dict[str, dict], path: Path) -> None:
    """Metrics against the number of input frames (the paper's Fig. 5)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sorted(results.values(), key=lambda r: r["n_frames"])
    n = [r["n_frames"] for r in rows]
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for m, label in _METRICS:
        ax.plot(n, [100 * (r[m] or 0.0) for r in rows], marker="o", label=label)
    ax.set_xlabel("consecutive frames n")
    ax.set_ylabel("%")
    ax.set_xticks(sorted(set(n)))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Temporal stability (frames sweep)")
    fig.tight_layout()
    _save_fig(fig, path)
    plt.close(fig)


def _save_fig(fig, path: Path) -> None:
    import io

    from tlsim.fsutil import atomic_write_bytes

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write_bytes(path, buf.getvalue())


def write_report(results: dict[str, dict], json_path: Path) -> list[Path]:
    """Markdown and the three figures next to ``json_path``; returns the files written."""
    from tlsim.fsutil import atomic_write_text

    stem = json_path.with_suffix("")
    md = stem.with_suffix(".md")
    atomic_write_text(md, markdown(results))
    files = [md]
    for key, title, suffix in (("by_distance", "Performance by target distance [m]", "_fig6_distance.png"),
                               ("by_scenario", "Performance in complex scenarios", "_fig7_scenario.png")):
        p = Path(f"{stem}{suffix}")
        plot_groups(results, key, title, p)
        files.append(p)
    p = Path(f"{stem}_fig5_frames.png")
    plot_frames_sweep(results, p)
    files.append(p)
    return files


def frames_sweep(model_dirs: Sequence[str], data: str, split: str = "test", data_format: str = "stld",
                 max_clips: int = 0) -> dict[str, dict]:
    """Evaluate several models (e.g. ViTLR-1, -3, -5, -7) on the same frames -> name -> JSON dict."""
    from tlsim.perception.data import TargetPolicy, read_clips
    from tlsim.perception.model import load_model_dir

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


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m tlsim.perception.evaluate", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="model folder (weights.pt + config.json), e.g. models/vitlr3")
    p.add_argument("--data", required=True, help="dataset folder (STLD) or DTLD folder/label file")
    p.add_argument("--data-format", default="stld", choices=("stld", "dtld"), help="dataset format (default stld)")
    p.add_argument("--split", default="test", choices=("train", "val", "test"), help="split to evaluate (default test)")
    p.add_argument("--json", required=True, metavar="PATH", help="write the metrics JSON here (report files next to it)")
    p.add_argument("--compare", nargs="*", default=[], metavar="MODEL", help="more model folders for the table and plots")
    p.add_argument("--backend", default="torch", choices=("torch", "onnx", "rknn"),
                   help="runtime: torch (batched), onnx or rknn (INT8 simulator), both streaming (default torch)")
    p.add_argument("--threads", type=int, default=2, help="torch CPU threads (default 2)")
    p.add_argument("--batch", type=int, default=8, help="frames per backbone/head batch (default 8)")
    p.add_argument("--max-clips", type=int, default=0, help="evaluate only the first N clips of the split (0 = all)")
    p.add_argument("--min-visibility", type=float, default=None, help="override the model's target policy visibility")
    p.add_argument("--nms-iou", type=float, default=None, metavar="IOU",
                   help="override the model's same-state NMS IoU (0 = off; models/<name>/config.json's nms_iou)")
    p.add_argument("--no-fps", action="store_true", help="skip the FPS measurement")
    p.add_argument("--no-report", action="store_true", help="write only the JSON (no markdown, no plots)")
    p.add_argument("--lights", default="", metavar="CSV",
                   help="also write one row per labelled light of --model: its clip, frame, distance, flags and "
                        "what happened to it at the best-F1 threshold (cause, best overlap and scores)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        import dataclasses

        import torch

        from tlsim.fsutil import atomic_write_text
        from tlsim.perception.data import TargetPolicy, read_clips
        from tlsim.perception.model import load_model_dir

        if args.threads < 1:
            raise TlsimError(f"--threads {args.threads} is not positive", "pass --threads 1 or more")
        torch.set_num_threads(args.threads)
        clips = read_clips(args.data, args.split, args.data_format)
        if args.max_clips:
            clips = clips[:args.max_clips]
        if not clips:
            raise TlsimError(f"split '{args.split}' of {args.data} has no clips", "check the dataset's splits.json")
        results = {}
        lights_rows = None
        for i, d in enumerate([args.model] + list(args.compare)):
            model, meta = load_model_dir(d)
            policy = TargetPolicy(**meta.get("policy", {}))
            if args.min_visibility is not None:
                policy = dataclasses.replace(policy, min_visibility=args.min_visibility)
            if args.nms_iou is not None:
                model.cfg = dataclasses.replace(model.cfg, nms_iou=args.nms_iou)
            if args.backend == "torch":
                res, records = evaluate_model(model, clips, policy, batch=args.batch, progress=sys.stderr.isatty())
            else:
                from tlsim.perception.runtime import StreamingVitlr, make_backend

                backend = make_backend(args.backend, model, d, threads=args.threads,
                                       progress=lambda m: print(m, file=sys.stderr))
                stream = StreamingVitlr(backend, model.cfg, score_threshold=0.01, max_detections=100)
                res, records = evaluate_stream(stream, clips, policy, progress=sys.stderr.isatty())
            if i == 0 and args.lights:
                lights_rows = light_table(clips, records, res, model.cfg)
            fps = None if args.no_fps else measure_fps(model, args.threads)
            name = model.cfg.name if model.cfg.name not in results else f"{model.cfg.name}:{d}"
            results[name] = to_json(res, name, args.split, fps)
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


if __name__ == "__main__":
    sys.exit(main())
