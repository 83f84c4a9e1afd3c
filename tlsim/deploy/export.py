"""``python -m tlsim.deploy.export``: a model folder's ONNX export, checked, and its INT8 build choice.

    python -m tlsim.deploy.export --model models/vitlr3 [--rknn --clips 8 --algorithms normal \\
        --fp16-through dark2,dark3 --head-fp16] [--int8]

Writes ``<model>/onnx/{backbone,head}.onnx`` (:mod:`tlsim.deploy.onnx_export`; checked: ONNX
checker, onnxruntime vs torch, the RKNN op set). With ``--rknn`` it also measures the INT8
quantization candidates on ``--clips`` validation clips against the float ONNX model
(:func:`select_quantization`), writes the choice to ``<model>/rknn/quant.json`` (with the measured
table) and rknn's per-layer ``accuracy_analysis`` of the chosen build under ``<model>/rknn/``.
With ``--int8`` (after ``--rknn`` when both are given) it extracts rknn-toolkit2's quantization
parameters of the build ``quant.json`` describes into ``<model>/rknn/int8_params.json``, which the
``int8`` backend (the same INT8 graph in onnxruntime, :mod:`tlsim.deploy.int8`) reads.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import torch

from tlsim.deploy import npu
from tlsim.deploy.evaluate import evaluate_stream
from tlsim.deploy.int8_params import extract_params
from tlsim.deploy.onnx_export import ALLOWED_OPS, check_onnx, ensure_onnx, onnx_dir
from tlsim.deploy.quant import DEFAULT_QUANT, QUANT_FILE
from tlsim.deploy.rknn_build import CALIB_DIR, TARGET, RknnBackend, accuracy_analysis, frame_input
from tlsim.deploy.runtime import OnnxBackend, StreamingVitlr
from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.vitlr.calib import load_calibration
from tlsim.vitlr.data import TargetPolicy, read_clips
from tlsim.vitlr.model import load_model_dir

#: The deployment budget a quantization candidate must meet: mAP@0.5 at most this many points
#: below the float model, at this estimated RV1126 frame rate (the paper's 25 FPS) or more.
ACCURACY_POINTS = 1.0
MIN_FPS_RV1126 = 25.0


def select_quantization(model, model_dir, clips, policy, candidates, progress=print) -> tuple[dict, list]:
    """Build the INT8 model with each candidate setting and measure mAP@0.5 on ``clips`` against the
    float ONNX model's -> (chosen settings, table rows).

    The choice is :func:`choose_quantization` of the measured rows (hybrid builds cost NPU time).
    """
    ref_stream = StreamingVitlr(OnnxBackend(ensure_onnx(model, model_dir)), model.cfg, 0.01, 100)
    ref, _ = evaluate_stream(ref_stream, clips, policy)
    rows = [{"setting": "fp32 onnx", "map50": ref["map50"], "f1": ref["f1"]}]
    progress(f"fp32 onnx: mAP@0.5 {ref['map50']:.4f} on {sum(len(c.frames) for c in clips)} frames")
    for quant in candidates:
        # Complete settings: RknnBackend.build fills missing keys from the model's saved quant.json,
        # which would turn a plain INT8 candidate into the previous choice's hybrid build.
        quant = {**DEFAULT_QUANT, **quant}
        t0 = time.perf_counter()
        backend = RknnBackend.build(model, model_dir, quant=quant)
        res, _ = evaluate_stream(StreamingVitlr(backend, model.cfg, 0.01, 100), clips, policy)
        backend.release()
        label = (
            quant["algorithm"]
            + (" + auto hybrid" if quant.get("auto_hybrid") else "")
            + (
                f" + fp16 {quant['fp16_from']} through {quant['fp16_through']}"
                if quant.get("fp16_from")
                else f" + fp16 through {quant['fp16_through']}"
                if quant.get("fp16_through")
                else ""
            )
            + (" + fp16 head outputs" if quant.get("head_fp16") else "")
        )
        fps = npu.estimate(onnx_dir(model_dir), model.cfg.frames, "rv1126", quant=quant)["fps"]
        row = {
            "setting": label,
            **quant,
            "map50": res["map50"],
            "f1": res["f1"],
            "delta_points": 100 * (res["map50"] - ref["map50"]),
            "npu_fps_rv1126": fps,
            "seconds": time.perf_counter() - t0,
        }
        rows.append(row)
        progress(
            f"int8 {label}: mAP@0.5 {res['map50']:.4f} ({row['delta_points']:+.2f} points), "
            f"RV1126 {fps:.1f} FPS, {row['seconds']:.0f} s"
        )
    best = choose_quantization(rows[1:])
    return {k: best.get(k, DEFAULT_QUANT[k]) for k in DEFAULT_QUANT}, rows


def choose_quantization(rows: list[dict]) -> dict:
    """The measured candidate to deploy, from rows with ``delta_points`` (mAP@0.5 vs float
    [points]) and ``npu_fps_rv1126``.

    The budget is a loss: a build at most :data:`ACCURACY_POINTS` below float (or above it; on
    240 frames a build can score higher by chance) at :data:`MIN_FPS_RV1126` or more is within
    it, and the fastest of those wins (ties: the earlier row). With none within it, the build
    that loses least.
    """
    ok = [r for r in rows if r["delta_points"] >= -ACCURACY_POINTS and r["npu_fps_rv1126"] >= MIN_FPS_RV1126]
    if ok:
        return max(ok, key=lambda r: r["npu_fps_rv1126"])
    return max(rows, key=lambda r: r["delta_points"])


def quantization_candidates(
    algorithms: str, hybrid: bool = False, fp16_through: str = "", fp16_from: str = "", head_fp16: str = ""
) -> list[dict]:
    """The settings the export measures, from its CLI options (comma-separated lists as strings).

    One plain INT8 build per algorithm, rknn's automatic hybrid if ``hybrid``, one custom hybrid
    per ``fp16_through`` stage (starting at ``fp16_from``, or the frame); ``head_fp16`` ``"also"``
    adds each of them with the head outputs in float16, ``"only"`` keeps just those.
    """
    cands = [
        {"algorithm": a.strip(), "method": "channel", "auto_hybrid": False} for a in algorithms.split(",") if a.strip()
    ]
    if hybrid:
        cands.append({"algorithm": "normal", "method": "channel", "auto_hybrid": True})
    for stage in (x.strip() for x in fp16_through.split(",") if x.strip()):
        cands.append(
            {
                "algorithm": "normal",
                "method": "channel",
                "auto_hybrid": False,
                "fp16_through": stage,
                "fp16_from": fp16_from,
            }
        )
    if head_fp16 not in ("", "also", "only"):
        raise ValueError(f"head_fp16 {head_fp16!r}: expected '', 'also' or 'only'")
    if head_fp16:
        cands = (cands if head_fp16 == "also" else []) + [{**c, "head_fp16": "outputs"} for c in cands]
    return cands


# -- CLI -------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m tlsim.deploy.export", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--model", required=True, help="model folder, e.g. models/vitlr3")
    p.add_argument("--rknn", action="store_true", help="also choose and record the INT8 RKNN quantization")
    p.add_argument("--data", default="data/stld", help="dataset for the quantization choice (val split)")
    p.add_argument("--clips", type=int, default=8, help="validation clips for the choice (default 8)")
    p.add_argument("--algorithms", default="normal,kl_divergence,mmse", help="candidate quantization algorithms")
    p.add_argument("--hybrid", action="store_true", help="also try rknn's automatic hybrid quantization")
    p.add_argument(
        "--fp16-through",
        default="",
        help="also try custom hybrid builds keeping the backbone in float16 "
        "from the frame through each of these stages, comma-separated (e.g. stem,dark2,dark3)",
    )
    p.add_argument(
        "--fp16-from",
        default="",
        help="with --fp16-through: start those float16 spans at this stage "
        "instead of the frame (e.g. --fp16-from dark3 --fp16-through dark3 keeps only dark3 in float16)",
    )
    p.add_argument(
        "--head-fp16",
        nargs="?",
        const="also",
        default="",
        choices=("also", "only"),
        help="try every candidate also (or 'only') with the head's box and state outputs in float16 (custom hybrid)",
    )
    p.add_argument(
        "--int8",
        action="store_true",
        help="extract rknn's INT8 quantization parameters into rknn/int8_params.json (for --backend int8)",
    )
    p.add_argument("--threads", type=int, default=2)
    return p


def export_checked(model, model_dir) -> Path:
    """The folder's ONNX export (made now if stale), checked against torch and the RKNN op set."""
    folder = ensure_onnx(model, model_dir)
    check = check_onnx(model, folder)
    bad = set(check["ops"]["backbone"]) | set(check["ops"]["head"])
    if bad - ALLOWED_OPS:
        raise TlsimError(
            f"the ONNX graphs use ops outside the RKNN set: {sorted(bad - ALLOWED_OPS)}",
            "replace those layers in tlsim/vitlr (the model's building blocks)",
        )
    print(
        f"onnx: {folder}/backbone.onnx, head.onnx  (onnxruntime vs torch: backbone "
        f"{check['backbone_max_abs_diff']:.2e}, head {check['head_max_abs_diff']:.2e})"
    )
    return folder


def record_quantization(args: argparse.Namespace, argv: list[str] | None, model, meta: dict) -> None:
    """``--rknn``: measure the candidates, write ``rknn/quant.json`` and the chosen build's analysis."""
    clips = read_clips(args.data, "val")[: args.clips]
    if not clips:
        raise TlsimError(f"{args.data} has no validation clips", "pass --data with a generated dataset")
    policy = TargetPolicy(**meta.get("policy", {}))
    cands = quantization_candidates(args.algorithms, args.hybrid, args.fp16_through, args.fp16_from, args.head_fp16)
    t0 = time.perf_counter()
    chosen, rows = select_quantization(model, args.model, clips, policy, cands)
    rdir = Path(args.model) / "rknn"
    record = {
        **chosen,
        "target": TARGET,
        "measured_on": f"{len(clips)} val clips of {args.data}",
        "candidates": rows,
        "seconds": time.perf_counter() - t0,
        "command": "python -m tlsim.deploy.export " + " ".join(argv if argv is not None else sys.argv[1:]),
    }
    atomic_write_text(rdir / QUANT_FILE, json.dumps(record, indent=1) + "\n")
    backend = RknnBackend.build(model, args.model, quant=chosen)
    window = load_calibration(CALIB_DIR)[0]
    cfg = model.cfg
    xs = [frame_input(path, cfg) for path in window[-cfg.frames :]]
    feats = [backend.backbone(x) for x in xs]
    accuracy_analysis(backend, [xs[-1]], feats, rdir)
    backend.release()
    print(f"rknn: chose {chosen} -> {rdir / QUANT_FILE}; accuracy analysis in {rdir}")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        torch.set_num_threads(args.threads)
        model, meta = load_model_dir(args.model)
        export_checked(model, args.model)
        if args.rknn:
            record_quantization(args, argv, model, meta)
        if args.int8:
            cmd = f"python -m tlsim.deploy.export --model {args.model} --int8"
            extract_params(model, args.model, command=cmd)
            print(f"int8: rknn's quantization parameters -> {Path(args.model) / 'rknn' / 'int8_params.json'}")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
