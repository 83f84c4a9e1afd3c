"""``python -m tlsim.vitlr.calibrate``: fit a model's state-confidence calibration on a split.

    python -m tlsim.vitlr.calibrate --model models/vitlr3 --data data/stld --split val [--backend torch]

Runs the model over every clip of the split as video from the clip's start, at the raw-score
threshold the recognizer applies (metrics.json's best-F1 one, at least 0.05), so the detections
calibrated are those the closed loop receives. ``--backend torch`` runs here; the deployed
runtimes (``onnx``, ``rknn``, ``int8``) run through the recognizer itself, streaming one frame at
a time, with the same options::

    python -m tlsim.recognition.vitlr --model models/vitlr3 --data data/stld --split val --backend onnx

(this layer knows nothing of deployment; ``tlsim.deploy.evaluate`` splits the same way). Each
detection is labelled correct when it matches a labelled light of its state at IoU >= 0.5
(greedy by score, one detection per light; the targets of
:func:`tlsim.vitlr.data.make_targets` with the model's policy, as ``tlsim.vitlr.evaluate``
uses). A detection on an ignore region (a light under the visibility or size limit, or whose
state is not in view) is neither right nor wrong there, and is left out here too.

Every method of :mod:`tlsim.vitlr.calibration` is scored by 2-fold cross-validation over the
clips (fit on one half of the clips, measure the ECE on the other half, both ways; averaged over
20 random halvings, since with 80 clips one halving's figure depends on where the few hard clips
land); the lowest cross-validated ECE is fitted on all detections and written to
``<model>/calibration.json`` with the figures (ECE raw, calibrated on the fit set, 2-fold CV;
per state; detections), and a reliability diagram to ``<model>/calibration.png``. The
recognizer applies the file from then on. The report also gives the state-wise ECE (each
state's detections on their own, weighted by count), which no cancellation between states
flatters; ``--detections`` caches the labelled detections so a refit needs no model run.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path
from typing import Callable

import numpy as np

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_bytes
from tlsim.vitlr.calibration import (
    CALIBRATION_FILE,
    METHODS,
    expected_calibration_error,
    fit_calibration,
    write_reliability_diagram,
)

#: IoU at which a detection matches a labelled light.
MATCH_IOU = 0.5
BACKENDS = ("torch", "onnx", "rknn", "int8")


def label_detections(clip, dets_per_frame, policy, state_set: str, num_states: int) -> dict:
    """Detections of one clip (one ``Detections`` per frame) -> arrays ``score, state, correct, ignored``."""
    from tlsim.vitlr.evaluate import image_records  # lazy: it brings the report and analysis modules
    from tlsim.vitlr.metrics import match_assignment  # lazy: as image_records; a cached refit needs neither

    out = {"score": [], "state": [], "correct": [], "ignored": []}
    for rec in image_records([clip], [dets_per_frame], policy, state_set):
        for label in range(num_states):
            m = match_assignment(rec, label, MATCH_IOU, max_dets=10**6)
            out["score"].append(rec.det_scores[m.order])
            out["state"].append(np.full(len(m.order), label, dtype=np.int64))
            out["correct"].append(m.gt_index >= 0)
            out["ignored"].append(m.ignored)
    return {k: np.concatenate(v) if v else np.zeros(0) for k, v in out.items()}


def collect(predict, clips, cfg, policy, progress_desc: str | None = None) -> dict:
    """``predict(clip)`` (one ``Detections`` per frame, the clip fed as video from its start) on
    every clip -> per-detection arrays ``score`` (raw), ``state``, ``correct``, ``ignored``,
    ``clip`` (index), and ``n_clips``."""
    it = clips
    if progress_desc:
        from tqdm import tqdm  # lazy: a terminal run's bar

        it = tqdm(clips, desc=progress_desc, unit="clip", leave=False)
    parts = []
    for ci, clip in enumerate(it):
        d = label_detections(clip, predict(clip), policy, cfg.state_set, cfg.num_states)
        d["clip"] = np.full(len(d["score"]), ci, dtype=np.int64)
        parts.append(d)
    keys = ("score", "state", "correct", "ignored", "clip")
    out = {k: np.concatenate([p[k] for p in parts]) if parts else np.zeros(0) for k in keys}
    out["n_clips"] = np.array(len(clips))
    return out


#: The most detections a frame gives the loop (:class:`tlsim.deploy.runtime.StreamingVitlr`'s
#: default, which the recognizer keeps; this layer may not import it).
STREAM_MAX_DETECTIONS = 50


def recognizer_threshold(model_dir: Path) -> float:
    """The raw-score threshold :class:`tlsim.recognition.vitlr.VitlrRecognizer` applies by default:
    ``metrics.json``'s best-F1 one (else 0.3), at least 0.05 (its rule; this layer may not import it)."""
    try:
        thr = float(json.loads((model_dir / "metrics.json").read_text(encoding="utf-8"))["score_threshold"])
    except (OSError, ValueError, KeyError, TypeError):
        thr = 0.3
    return max(0.05, thr)


def torch_detector(args, model_dir: Path):
    """The float torch model, as the recognizer's torch backend computes it (each frame's backbone
    once, the head on the cached window, the first frame repeated before a clip's start) ->
    (config, config.json dict, raw-score threshold, ``predict(clip)``)."""
    from tlsim.vitlr.evaluate import predict_clip  # lazy: torch (about 3 s); --help needs none of it
    from tlsim.vitlr.model import load_model_dir  # lazy: torch, as predict_clip

    model, meta = load_model_dir(model_dir)
    thr = recognizer_threshold(model_dir)
    return model.cfg, meta, thr, lambda c: predict_clip(model, c, 8, thr, STREAM_MAX_DETECTIONS)


#: ``detector(args, model_dir) -> (VitlrConfig, config.json dict, raw-score threshold, predict)``:
#: where the detections come from (:func:`torch_detector` here; the deployed backends through the
#: recognizer itself, ``python -m tlsim.recognition.vitlr``).
Detector = Callable[[argparse.Namespace, Path], tuple]


#: Random 2-fold splits of the clips the cross-validated ECE averages over: with 80 clips, one
#: split's figure swings by about +-0.013 (ViTLR-3, 20 splits) with which hard clips land where.
CV_REPEATS = 20


def clip_folds(n_clips: int, repeats: int = CV_REPEATS, seed: int = 0) -> list[np.ndarray]:
    """``repeats`` random halvings of ``n_clips`` clips: each an (n_clips,) array of fold 0 / 1.

    Whole clips go to one side: the frames of one video look alike, and splitting them would
    measure on near-copies of what was fitted.
    """
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(repeats):
        fold = np.zeros(n_clips, dtype=np.int64)
        fold[rng.permutation(n_clips)[: n_clips // 2]] = 1
        out.append(fold)
    return out


def statewise_ece(probs, states, correct, bins: int = 15) -> float:
    """The ECE of each state's detections on their own, weighted by their count: what a reader who
    knows the state sees (the pooled ECE lets one state's over- and another's underconfidence cancel)."""
    total = sum(
        (states == k).sum() * expected_calibration_error(probs[states == k], correct[states == k], bins)
        for k in np.unique(states)
    )
    return float(total / max(1, len(states)))


def cross_validate(scores, states, correct, folds, state_names, method: str, bins: int = 15):
    """Fit on one fold, measure on the other, both ways -> (held-out probabilities, per-fold ECEs,
    per-fold state-wise ECEs)."""
    out = np.empty(len(scores), dtype=np.float64)
    eces, statewise = [], []
    for f in (0, 1):
        test = folds == f
        cal = fit_calibration(scores[~test], states[~test], correct[~test], state_names, method)
        out[test] = cal.apply(scores[test], states[test])
        eces.append(expected_calibration_error(out[test], correct[test], bins))
        statewise.append(statewise_ece(out[test], states[test], correct[test], bins))
    return out, eces, statewise


def calibrate_detections(
    d: dict, state_names, bins: int = 15, methods=METHODS, repeats: int = CV_REPEATS, n_clips: int | None = None
) -> tuple:
    """Fit and score calibrations on collected detections -> (chosen StateCalibration, report dict,
    probabilities ``raw``, ``calibrated`` (fit set), ``cv`` (held out, the first split), ``correct``).

    The cross-validated ECE (``ece_cv2``) of a method is the mean, over ``repeats`` random 2-fold
    splits of the clips (:func:`clip_folds`), of the ECE measured on each half with the map
    fitted on the other half; the method with the lowest is fitted on everything.

    Args:
        d: arrays ``score, state, correct, ignored, clip`` (:func:`collect`).
        n_clips: clips in the split (those without detections count too); None: from ``d``.
    """
    keep = ~d["ignored"].astype(bool)
    scores, states = d["score"][keep].astype(np.float64), d["state"][keep].astype(np.int64)
    correct = d["correct"][keep].astype(np.float64)
    clip = d["clip"][keep].astype(np.int64)
    if n_clips is None:
        n_clips = int(d["clip"].max()) + 1 if len(d["clip"]) else 0
    if len(scores) == 0:
        raise TlsimError("the model made no detections on the split", "check --data and --split, or the model")
    if len(np.unique(clip)) < 2:
        raise TlsimError("the detections come from fewer than two clips", "calibrate on a split with more clips")
    # a halving that puts every detection on one side measures nothing
    splits = [f[clip] for f in clip_folds(n_clips, repeats)]
    splits = [f for f in splits if len(np.unique(f)) == 2]
    if not splits:
        raise TlsimError("no halving of the clips puts detections on both sides", "calibrate on more clips")
    cv, per_fold, per_fold_states = {}, {}, {}
    for m in methods:
        runs = [cross_validate(scores, states, correct, f, state_names, m, bins) for f in splits]
        cv[m] = runs[0][0]
        per_fold[m] = np.array([e for _, eces, _ in runs for e in eces])
        per_fold_states[m] = np.array([e for _, _, eces in runs for e in eces])
    best = min(methods, key=lambda m: per_fold[m].mean())
    cal = fit_calibration(scores, states, correct, state_names, best)
    fitted = cal.apply(scores, states)
    per_state = {}
    for k, name in enumerate(state_names):
        sel = states == k
        per_state[name] = {
            "detections": int(sel.sum()),
            "fraction_correct": round(float(correct[sel].mean()), 4) if sel.any() else None,
            "mean_raw_score": round(float(scores[sel].mean()), 4) if sel.any() else None,
            "ece_raw": round(expected_calibration_error(scores[sel], correct[sel], bins), 4),
            "ece_calibrated": round(expected_calibration_error(fitted[sel], correct[sel], bins), 4),
            # held out (the first split, both halves pooled): per state, halves hold too few
            "ece_cv2_pooled": round(expected_calibration_error(cv[best][sel], correct[sel], bins), 4),
        }
    e = per_fold[best]
    report = {
        "method": best,
        "bins": bins,
        "detections": int(len(scores)),
        "correct": int(correct.sum()),
        "ignored_detections": int((~keep).sum()),
        "clips": int(n_clips),
        "clips_with_detections": int(len(np.unique(clip))),
        "ece_raw": round(expected_calibration_error(scores, correct, bins), 4),
        "ece_calibrated": round(expected_calibration_error(fitted, correct, bins), 4),
        "ece_cv2": round(float(e.mean()), 4),
        "ece_cv2_sd": round(float(e.std()), 4),
        "ece_cv2_max": round(float(e.max()), 4),
        "cv_splits": len(splits),
        "ece_cv2_by_method": {m: round(float(v.mean()), 4) for m, v in per_fold.items()},
        "ece_statewise_raw": round(statewise_ece(scores, states, correct, bins), 4),
        "ece_statewise_calibrated": round(statewise_ece(fitted, states, correct, bins), 4),
        "ece_statewise_cv2_by_method": {m: round(float(v.mean()), 4) for m, v in per_fold_states.items()},
        "by_state": per_state,
    }
    return cal, report, {"raw": scores, "calibrated": fitted, "cv": cv[best], "correct": correct}


def build_parser(prog: str = "python -m tlsim.vitlr.calibrate", description: str = __doc__) -> argparse.ArgumentParser:
    """The CLI (of this module and, with its own ``prog`` and text, of ``tlsim.recognition.vitlr``)."""
    p = argparse.ArgumentParser(
        prog=prog, description=description, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "--model", required=True, help="model folder, e.g. models/vitlr3 (calibration.json is written there)"
    )
    p.add_argument("--data", required=True, help="dataset folder (STLD) or DTLD folder/label file")
    p.add_argument("--data-format", default="stld", choices=("stld", "dtld"), help="dataset format (default stld)")
    p.add_argument("--split", default="val", choices=("train", "val", "test"), help="split to fit on (default val)")
    p.add_argument(
        "--backend",
        default="torch" if prog.startswith("python -m tlsim.vitlr") else "onnx",
        choices=BACKENDS,
        help="runtime the detections come from: torch here; onnx, rknn and int8 (and torch streaming) "
        "through the recognizer, python -m tlsim.recognition.vitlr",
    )
    p.add_argument("--threads", type=int, default=2, help="CPU threads of torch / onnxruntime (default 2)")
    p.add_argument("--max-clips", type=int, default=0, help="only the first N clips of the split (0 = all)")
    p.add_argument("--bins", type=int, default=15, help="equal-width ECE bins (default 15)")
    p.add_argument(
        "--method",
        default="auto",
        choices=("auto",) + METHODS,
        help="calibration map (default auto: lowest 2-fold CV ECE)",
    )
    p.add_argument(
        "--detections",
        default="",
        metavar="NPZ",
        help="cache of the labelled detections: read it when it exists (no model run), else write it",
    )
    return p


def _load_detections(path: Path) -> dict:
    try:
        with np.load(path, allow_pickle=False) as z:
            keys = ("score", "state", "correct", "ignored", "clip", "n_clips", "score_threshold")
            return {k: z[k] for k in keys}
    except (OSError, ValueError, KeyError) as err:
        raise TlsimError(f"{path}: not a detections cache ({err})", "delete it to run the model again") from None


def _save_detections(path: Path, d: dict) -> None:
    buf = io.BytesIO()
    np.savez_compressed(buf, **d)
    atomic_write_bytes(path, buf.getvalue())


def _detections(args, detector: Detector) -> tuple[dict, list]:
    """The labelled detections (from ``--detections`` when cached) -> (arrays, the model's states)."""
    model_dir = Path(args.model)
    cache = Path(args.detections) if args.detections else None
    if cache is not None and cache.is_file():
        d = _load_detections(cache)
        from tlsim.vitlr.model import load_model_dir  # lazy: torch (about 3 s), for the model's state names

        return d, list(load_model_dir(model_dir)[0].cfg.states)
    from tlsim.vitlr.data import TargetPolicy, read_clips  # lazy: cv2 and the readers; --help needs neither

    clips = read_clips(args.data, args.split, args.data_format)
    if args.max_clips:
        clips = clips[: args.max_clips]
    if len(clips) < 2:
        raise TlsimError(
            f"split '{args.split}' of {args.data} has {len(clips)} clip(s); 2-fold CV needs two or more",
            "render the split (python -m tlsim.render.dataset ... --only-split val) or pass another --split",
        )
    cfg, meta, threshold, predict = detector(args, model_dir)
    policy = TargetPolicy(**meta.get("policy", {}))
    desc = f"calibrate {cfg.name} ({args.backend})" if sys.stderr.isatty() else None
    d = collect(predict, clips, cfg, policy, desc)
    d["score_threshold"] = np.array(threshold)
    if cache is not None:
        _save_detections(cache, d)
    return d, list(cfg.states)


def _command(args) -> str:
    return (
        f"{args.prog} --model {args.model} --data {args.data} --split {args.split}"
        f" --backend {args.backend} --threads {args.threads}"
        + (f" --max-clips {args.max_clips}" if args.max_clips else "")
        + (f" --bins {args.bins}" if args.bins != 15 else "")
        + (f" --method {args.method}" if args.method != "auto" else "")
        + (f" --detections {args.detections}" if args.detections else "")
    )


def _write(args, d: dict, states: list) -> None:
    """Fit, then write calibration.json and calibration.png into the model folder and print the figures."""
    model_dir = Path(args.model)
    methods = METHODS if args.method == "auto" else (args.method,)
    cal, report, probs = calibrate_detections(d, states, args.bins, methods, n_clips=int(d["n_clips"]))
    report = {
        "command": _command(args),
        "data": str(args.data),
        "split": args.split,
        "backend": args.backend,
        "score_threshold_raw": round(float(d["score_threshold"]), 4),
        **report,
    }
    png = model_dir / "calibration.png"
    write_reliability_diagram(
        png,
        {
            "raw": (probs["raw"], probs["correct"]),
            f"calibrated, fit set ({report['method']})": (probs["calibrated"], probs["correct"]),
            "held out (one 2-fold split, halves pooled)": (probs["cv"], probs["correct"]),
        },
        bins=args.bins,
        title=f"{model_dir.name} ({args.backend}) on {args.split}: {report['detections']} detections",
        note=(
            f"ECE raw {report['ece_raw']:.3f}\n"
            f"calibrated, fit set {report['ece_calibrated']:.3f}\n"
            f"2-fold CV {report['ece_cv2']:.3f}\n"
            f"  (mean of {2 * report['cv_splits']} held-out\n"
            f"   halves; sd {report['ece_cv2_sd']:.3f})"
        ),
    )
    cal.save(model_dir / CALIBRATION_FILE, report)
    print(json.dumps({k: v for k, v in report.items() if k != "by_state"}, indent=1))
    for name, s in report["by_state"].items():
        print(
            f"  {name}: {s['detections']} detections, {s['fraction_correct']} correct, ECE raw {s['ece_raw']}"
            f" calibrated {s['ece_calibrated']} held out (pooled) {s['ece_cv2_pooled']}"
        )
    print(f"wrote {model_dir / CALIBRATION_FILE} and {png}")


def run(args: argparse.Namespace, detector: Detector = torch_detector) -> int:
    """The CLI's work for parsed ``args``, the detections from ``detector`` -> exit status."""
    try:
        if args.threads < 1 or args.bins < 1:
            raise TlsimError("--threads and --bins must be >= 1", "pass positive values")
        d, states = _detections(args, detector)
        _write(args, d, states)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    args.prog = parser.prog
    if args.backend != "torch":
        err = TlsimError(
            f"--backend {args.backend} is a deployed runtime, not run here",
            "run python -m tlsim.recognition.vitlr with the same options (the recognizer calibrates itself)",
        )
        print(f"error: {err}", file=sys.stderr)
        return 2
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
