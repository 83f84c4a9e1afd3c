"""ONNX export of ViTLR (opset 17, static shapes), in the two pieces a runtime runs.

* ``backbone.onnx``: input ``frame`` (1, 3, H, W) float RGB in [0, 1] -> ``features``
  (1, 2 D_f, H/8, W/8). Run once per new frame; keep the last n outputs.
* ``head.onnx``: inputs ``feat_0`` ... ``feat_{n-1}`` (oldest first, each (1, 2 D_f, H/8, W/8)) ->
  ``boxes`` (1, 4, qh, qw) normalised cxcywh and ``logits`` (1, l + 1, qh, qw). Decode them with
  :func:`tlsim.perception.postprocess.maps_to_queries` and :func:`~tlsim.perception.postprocess.decode`.
* ``vitlr.onnx`` (optional): inputs ``frame_0`` ... ``frame_{n-1}`` (1, 3, H, W) -> the same two maps.

The exporter is torch's TorchScript-based one (``dynamo=False``): it needs no onnxscript and
keeps every shape a constant. :data:`ALLOWED_OPS` lists the op types the graphs may contain (the
RKNN-friendly set); :func:`op_types` reads them back for a check.
"""

from __future__ import annotations

import os
import time
import warnings
from pathlib import Path

import torch
from torch import nn

from tlsim.perception.model import Vitlr

OPSET = 17

#: ONNX op types the exported graphs are allowed to hold. BatchNormalization is folded into the
#: convs on export; Transpose appears only around LayerNormalization; Identity only aliases
#: initializers that the exporter de-duplicated (e.g. equal folded biases), a no-op for RKNN.
ALLOWED_OPS = frozenset({
    "Conv", "BatchNormalization", "LayerNormalization", "Relu", "Sigmoid", "Mul", "Add", "Resize", "MaxPool",
    "Concat", "Transpose", "Constant", "Identity",
})


class _Head(nn.Module):
    def __init__(self, model: Vitlr) -> None:
        super().__init__()
        self.head = model.temporal_head

    def forward(self, *feats):
        return self.head.forward_maps(list(feats))


class _Full(nn.Module):
    def __init__(self, model: Vitlr) -> None:
        super().__init__()
        self.model = model

    def forward(self, *frames):
        return self.model.temporal_head.forward_maps([self.model.backbone(f) for f in frames])


#: Bumped when the exported graph changes for the same weights (cached ONNX files are redone).
#: 2: the SPP pools as a cascade of 5x5 max pools (see :class:`~tlsim.perception.model.SPPBottleneck`).
EXPORT_VERSION = 2


def _export(module: nn.Module, args: tuple, path: Path, input_names, output_names) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript exporter is deprecated upstream; it is the static one
        torch.onnx.export(module, args, str(tmp), opset_version=OPSET, dynamo=False, do_constant_folding=True,
                          input_names=list(input_names), output_names=list(output_names))
    os.replace(tmp, path)


def export_onnx(model: Vitlr, folder: str | os.PathLike, full: bool = False) -> dict[str, Path]:
    """Write ``backbone.onnx`` and ``head.onnx`` (and ``vitlr.onnx`` if ``full``) into ``folder``."""
    folder = Path(folder)
    cfg = model.cfg
    frame = torch.zeros(1, 3, cfg.input_h, cfg.input_w)
    feats = tuple(torch.zeros(1, cfg.feature_channels, *cfg.feature_size) for _ in range(cfg.frames))
    out = {"backbone": folder / "backbone.onnx", "head": folder / "head.onnx"}
    was_training = model.training
    # The wrappers must be in eval mode too: the exporter restores each module's mode afterwards,
    # and a wrapper left in training mode would put the model's BatchNorms back into training.
    head, whole = _Head(model).eval(), _Full(model).eval()
    try:
        with torch.no_grad():
            _export(model.eval().backbone, (frame,), out["backbone"], ["frame"], ["features"])
            _export(head, feats, out["head"], [f"feat_{k}" for k in range(cfg.frames)], ["boxes", "logits"])
            if full:
                out["full"] = folder / "vitlr.onnx"
                frames = tuple(torch.zeros(1, 3, cfg.input_h, cfg.input_w) for _ in range(cfg.frames))
                _export(whole, frames, out["full"], [f"frame_{k}" for k in range(cfg.frames)], ["boxes", "logits"])
    finally:
        model.train(was_training)
    return out


def op_types(path: str | os.PathLike) -> set[str]:
    """The set of op types in an ONNX file."""
    import onnx

    return {node.op_type for node in onnx.load(str(path)).graph.node}


# -- checks and the CLI ----------------------------------------------------------------------------


def check_onnx(model: Vitlr, folder: str | os.PathLike, seed: int = 0) -> dict:
    """ONNX checker on both files, and onnxruntime against torch on random inputs.

    Returns ``{"backbone_max_abs_diff", "head_max_abs_diff", "ops"}``.
    """
    import numpy as np
    import onnx
    import onnxruntime as ort

    folder = Path(folder)
    cfg = model.cfg
    g = torch.Generator().manual_seed(seed)
    frame = torch.rand(1, 3, cfg.input_h, cfg.input_w, generator=g)
    out = {"ops": {}}
    model = model.eval()
    with torch.no_grad():
        feat = model.backbone(frame)
        feats = [feat] + [model.backbone(torch.rand(1, 3, cfg.input_h, cfg.input_w, generator=g))
                          for _ in range(cfg.frames - 1)]
        ref = model.temporal_head.forward_maps(feats)
    for name in ("backbone", "head"):
        path = folder / f"{name}.onnx"
        onnx.checker.check_model(onnx.load(str(path)))
        out["ops"][name] = sorted(op_types(path))
        sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
        if name == "backbone":
            got = sess.run(None, {"frame": frame.numpy()})
            out["backbone_max_abs_diff"] = float(np.abs(got[0] - feat.numpy()).max())
        else:
            got = sess.run(None, {f"feat_{k}": f.numpy() for k, f in enumerate(feats)})
            out["head_max_abs_diff"] = float(max(np.abs(a - b.numpy()).max() for a, b in zip(got, ref)))
    return out


#: The deployment budget a quantization candidate must meet: mAP@0.5 at most this many points
#: below the float model, at this estimated RV1126 frame rate (the paper's 25 FPS) or more.
ACCURACY_POINTS = 1.0
MIN_FPS_RV1126 = 25.0


def select_quantization(model, model_dir, clips, policy, candidates, progress=print) -> tuple[dict, list]:
    """Build the INT8 model with each candidate setting and measure mAP@0.5 on ``clips`` against the
    float ONNX model's -> (chosen settings, table rows).

    The choice is :func:`choose_quantization` of the measured rows (hybrid builds cost NPU time).
    """
    from tlsim.perception import npu
    from tlsim.perception.evaluate import evaluate_stream
    from tlsim.perception.rknn_build import DEFAULT_QUANT, RknnBackend
    from tlsim.perception.runtime import OnnxBackend, StreamingVitlr, ensure_onnx, onnx_dir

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
        label = quant["algorithm"] + (" + auto hybrid" if quant.get("auto_hybrid") else "") \
            + (f" + fp16 {quant['fp16_from']} through {quant['fp16_through']}" if quant.get("fp16_from")
               else f" + fp16 through {quant['fp16_through']}" if quant.get("fp16_through") else "") \
            + (" + fp16 head outputs" if quant.get("head_fp16") else "")
        fps = npu.estimate(onnx_dir(model_dir), model.cfg.frames, "rv1126", quant=quant)["fps"]
        row = {"setting": label, **quant, "map50": res["map50"], "f1": res["f1"],
               "delta_points": 100 * (res["map50"] - ref["map50"]), "npu_fps_rv1126": fps,
               "seconds": time.perf_counter() - t0}
        rows.append(row)
        progress(f"int8 {label}: mAP@0.5 {res['map50']:.4f} ({row['delta_points']:+.2f} points), "
                 f"RV1126 {fps:.1f} FPS, {row['seconds']:.0f} s")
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


def quantization_candidates(algorithms: str, hybrid: bool = False, fp16_through: str = "", fp16_from: str = "",
                            head_fp16: str = "") -> list[dict]:
    """The settings the export measures, from its CLI options (comma-separated lists as strings).

    One plain INT8 build per algorithm, rknn's automatic hybrid if ``hybrid``, one custom hybrid
    per ``fp16_through`` stage (starting at ``fp16_from``, or the frame); ``head_fp16`` ``"also"``
    adds each of them with the head outputs in float16, ``"only"`` keeps just those.
    """
    cands = [{"algorithm": a.strip(), "method": "channel", "auto_hybrid": False} for a in algorithms.split(",") if a.strip()]
    if hybrid:
        cands.append({"algorithm": "normal", "method": "channel", "auto_hybrid": True})
    for stage in (x.strip() for x in fp16_through.split(",") if x.strip()):
        cands.append({"algorithm": "normal", "method": "channel", "auto_hybrid": False, "fp16_through": stage,
                      "fp16_from": fp16_from})
    if head_fp16 not in ("", "also", "only"):
        raise ValueError(f"head_fp16 {head_fp16!r}: expected '', 'also' or 'only'")
    if head_fp16:
        cands = (cands if head_fp16 == "also" else []) + [{**c, "head_fp16": "outputs"} for c in cands]
    return cands


def main(argv: list[str] | None = None) -> int:
    """``python -m tlsim.perception.export --model models/vitlr3 [--rknn] [--data data/stld]``.

    Writes ``<model>/onnx/{backbone,head}.onnx`` (checked: ONNX checker, onnxruntime vs torch).
    With ``--rknn`` it also measures the INT8 quantization candidates on ``--clips`` validation
    clips, writes the choice to ``<model>/rknn/quant.json`` (with the measured table) and rknn's
    per-layer ``accuracy_analysis`` of the chosen build under ``<model>/rknn/``.
    """
    import argparse
    import json
    import sys
    import time as _time

    from tlsim.errors import TlsimError

    p = argparse.ArgumentParser(prog="python -m tlsim.perception.export", description=main.__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="model folder, e.g. models/vitlr3")
    p.add_argument("--rknn", action="store_true", help="also choose and record the INT8 RKNN quantization")
    p.add_argument("--data", default="data/stld", help="dataset for the quantization choice (val split)")
    p.add_argument("--clips", type=int, default=8, help="validation clips for the choice (default 8)")
    p.add_argument("--algorithms", default="normal,kl_divergence,mmse", help="candidate quantization algorithms")
    p.add_argument("--hybrid", action="store_true", help="also try rknn's automatic hybrid quantization")
    p.add_argument("--fp16-through", default="", help="also try custom hybrid builds keeping the backbone in float16 "
                   "from the frame through each of these stages, comma-separated (e.g. stem,dark2,dark3)")
    p.add_argument("--fp16-from", default="", help="with --fp16-through: start those float16 spans at this stage "
                   "instead of the frame (e.g. --fp16-from dark3 --fp16-through dark3 keeps only dark3 in float16)")
    p.add_argument("--head-fp16", nargs="?", const="also", default="", choices=("also", "only"),
                   help="try every candidate also (or 'only') with the head's box and state outputs in float16 "
                   "(custom hybrid)")
    p.add_argument("--threads", type=int, default=2)
    args = p.parse_args(argv)
    try:
        from tlsim.fsutil import atomic_write_text
        from tlsim.perception.model import load_model_dir
        from tlsim.perception.runtime import ensure_onnx

        torch.set_num_threads(args.threads)
        model, meta = load_model_dir(args.model)
        folder = ensure_onnx(model, args.model)
        check = check_onnx(model, folder)
        bad = set(check["ops"]["backbone"]) | set(check["ops"]["head"])
        if bad - ALLOWED_OPS:
            raise TlsimError(f"the ONNX graphs use ops outside the RKNN set: {sorted(bad - ALLOWED_OPS)}",
                             "replace those layers in tlsim/perception/model.py")
        print(f"onnx: {folder}/backbone.onnx, head.onnx  (onnxruntime vs torch: backbone "
              f"{check['backbone_max_abs_diff']:.2e}, head {check['head_max_abs_diff']:.2e})")
        if args.rknn:
            from tlsim.perception.calib import load_calibration
            from tlsim.perception.data import TargetPolicy, read_clips
            from tlsim.perception.rknn_build import (CALIB_DIR, QUANT_FILE, TARGET, RknnBackend, accuracy_analysis,
                                                     frame_input)

            clips = read_clips(args.data, "val")[: args.clips]
            if not clips:
                raise TlsimError(f"{args.data} has no validation clips", "pass --data with a generated dataset")
            policy = TargetPolicy(**meta.get("policy", {}))
            cands = quantization_candidates(args.algorithms, args.hybrid, args.fp16_through, args.fp16_from,
                                            args.head_fp16)
            t0 = _time.perf_counter()
            chosen, rows = select_quantization(model, args.model, clips, policy, cands)
            rdir = Path(args.model) / "rknn"
            record = {**chosen, "target": TARGET, "measured_on": f"{len(clips)} val clips of {args.data}",
                      "candidates": rows, "seconds": _time.perf_counter() - t0,
                      "command": "python -m tlsim.perception.export " + " ".join(argv if argv is not None else sys.argv[1:])}
            atomic_write_text(rdir / QUANT_FILE, json.dumps(record, indent=1) + "\n")
            backend = RknnBackend.build(model, args.model, quant=chosen)
            window = load_calibration(CALIB_DIR)[0]
            cfg = model.cfg
            xs = [frame_input(path, cfg) for path in window[-cfg.frames:]]
            feats = [backend.backbone(x) for x in xs]
            accuracy_analysis(backend, [xs[-1]], feats, rdir)
            backend.release()
            print(f"rknn: chose {chosen} -> {rdir / QUANT_FILE}; accuracy analysis in {rdir}")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
