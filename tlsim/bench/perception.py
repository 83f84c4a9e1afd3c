"""ViTLR deployment figures: wall ms per frame per backend, estimated NPU speed, INT8 vs FP32 mAP.

For each committed model (vitlr1, vitlr3, vitlr5):

* ``backend_ms``: wall milliseconds per frame in streaming mode (one backbone pass per new frame
  plus the head on the cached window, post-processing included) on this machine, measured on
  the same ``frames`` frames for torch, onnx and rknn (the INT8 simulator; its wall time is no
  NPU figure);
* ``npu_ms`` / ``npu_fps``: the NPU timing model's estimate (:mod:`tlsim.deploy.npu`) for
  RV1126 and RV1126B;
* ``map50_fp32`` / ``map50_int8``: mAP@0.5 of the float ONNX model and of the INT8 RKNN model on
  the same fixed test frames (the first ``clips`` clips of the test split).
"""

from __future__ import annotations

import time
from pathlib import Path

from tlsim.deploy import npu
from tlsim.deploy.evaluate import evaluate_stream
from tlsim.deploy.onnx_export import ensure_onnx
from tlsim.deploy.quant import read_quant
from tlsim.deploy.runtime import StreamingVitlr, make_backend
from tlsim.errors import TlsimError
from tlsim.vitlr.data import TargetPolicy, load_image, read_clips
from tlsim.vitlr.model import load_model_dir

MODELS = ("vitlr1", "vitlr3", "vitlr5")


def _ms_per_frame(stream, images, warmup: int = 2) -> float:
    stream.reset()
    for im in images[:warmup]:
        stream.push(im)
    t0 = time.perf_counter()
    for im in images[warmup:]:
        stream.push(im)
    return 1e3 * (time.perf_counter() - t0) / max(1, len(images) - warmup)


def bench_perception(
    models_dir: Path,
    data: str = "data/stld",
    clips: int = 4,
    frames: int = 30,
    threads: int | None = None,
    models=MODELS,
) -> dict:
    test = read_clips(data, "test")[:clips]
    if not test:
        raise TlsimError(
            f"{data} has no test split", "generate the dataset: python -m tlsim.render.dataset --out data/stld --seed 0"
        )
    images = [load_image(f.path) for c in test for f in c.frames][:frames]
    out: dict = {
        "data": data,
        "test_clips": len(test),
        "test_frames": sum(len(c.frames) for c in test),
        "timing_frames": len(images),
        "threads": threads,
        "models": {},
    }
    cal = npu.calibrate()
    out["npu_anchors"] = cal.anchors
    for name in models:
        folder = Path(models_dir) / name
        entry: dict = {}
        try:
            model, meta = load_model_dir(folder)
        except TlsimError as err:
            out["models"][name] = {"unavailable": str(err)}
            continue
        policy = TargetPolicy(**meta.get("policy", {}))
        onnx_dir = ensure_onnx(model, folder)
        entry["npu_ms"], entry["npu_fps"] = {}, {}
        quant = read_quant(folder)
        entry["quant"] = quant
        for chip in ("rv1126", "rv1126b"):
            est = npu.estimate(onnx_dir, model.cfg.frames, chip, quant=quant)
            entry["npu_ms"][chip] = round(est["ms"], 2)
            entry["npu_fps"][chip] = round(est["fps"], 1)
        entry["npu_ms_full_model_rv1126"] = round(
            npu.estimate(onnx_dir, model.cfg.frames, "rv1126", streaming=False, quant=quant)["ms"], 2
        )
        # All-INT8 figure too: the cache claim (ViTLR-5 vs ViTLR-3) compares like with like.
        entry["npu_ms_all_int8_rv1126"] = round(npu.estimate(onnx_dir, model.cfg.frames, "rv1126")["ms"], 2)
        entry["backend_ms"] = {}
        for backend in ("torch", "onnx", "rknn"):
            be = make_backend(backend, model, folder, threads=threads)
            stream = StreamingVitlr(be, model.cfg, score_threshold=0.05)
            entry["backend_ms"][backend] = round(_ms_per_frame(stream, images), 1)
            if backend in ("onnx", "rknn"):
                res, _ = evaluate_stream(StreamingVitlr(be, model.cfg, 0.01, 100), test, policy)
                entry["map50_fp32" if backend == "onnx" else "map50_int8"] = round(res["map50"], 4)
            if hasattr(be, "release"):
                be.release()
        entry["int8_delta_points"] = round(100 * (entry["map50_int8"] - entry["map50_fp32"]), 2)
        out["models"][name] = entry
    m = out["models"]
    if "npu_ms" in m.get("vitlr3", {}) and "npu_ms" in m.get("vitlr5", {}):
        out["vitlr5_over_vitlr3_npu_cost"] = round(
            m["vitlr5"]["npu_ms_all_int8_rv1126"] / m["vitlr3"]["npu_ms_all_int8_rv1126"], 3
        )
        out["vitlr5_over_vitlr3_npu_cost_as_deployed"] = round(
            m["vitlr5"]["npu_ms"]["rv1126"] / m["vitlr3"]["npu_ms"]["rv1126"], 3
        )
    return out
