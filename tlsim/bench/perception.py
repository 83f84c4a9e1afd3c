"""ViTLR deployment figures: wall ms per frame per backend, estimated NPU speed, INT8 vs FP32 mAP,
and the onnxruntime INT8 emulation against the RKNN simulator.

For each committed model (vitlr1, vitlr3, vitlr5), on the first ``clips`` clips of ``split``
(``test`` by default; ``val`` for the clips the quantization was chosen on):

* ``backend_ms``: wall milliseconds per frame in streaming mode (one backbone pass per new frame
  plus the head on the cached window, post-processing included) on this machine, measured on
  the same ``frames`` frames for torch, onnx, rknn (the INT8 simulator; its wall time is no
  NPU figure) and int8 (the same INT8 graph emulated in onnxruntime, :mod:`tlsim.deploy.int8`);
* ``npu_ms`` / ``npu_fps``: the NPU timing model's estimate (:mod:`tlsim.deploy.npu`) for
  RV1126 and RV1126B;
* ``map50_fp32`` / ``map50_int8`` / ``map50_int8_emulated``: mAP@0.5 of the float ONNX model,
  of the INT8 RKNN model and of its emulation on those frames; ``int8_delta_points`` (RKNN minus
  float) and ``int8_minus_rknn_map50`` (emulation minus RKNN), in points;
* ``int8_rknn_agreement``: per frame, the detections of the emulation and of the RKNN simulator
  (at the model's deployed score threshold, ``metrics.json``'s best-F1 one, at least 0.05)
  matched one to one with the same state and IoU >= 0.9, as a fraction of all detections of
  both (a frame where neither has any agrees), averaged over the frames;
  ``int8_rknn_agreement_pooled`` is the same fraction over all detections of all frames,
  ``int8_rknn_frames_identical`` the share of frames where every detection matched,
  ``int8_rknn_agreement_iou50`` the agreement at IoU >= 0.5 (the same lights and states, boxes
  aside) and ``fp32_rknn_agreement`` the float model's agreement with the simulator, for scale.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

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


#: IoU at which an emulated detection counts as the RKNN simulator's.
AGREEMENT_IOU = 0.9


def _iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n, 4) x (m, 4) xyxy -> (n, m) IoU."""
    lt = np.maximum(a[:, None, :2], b[None, :, :2])
    rb = np.minimum(a[:, None, 2:], b[None, :, 2:])
    inter = np.prod(np.clip(rb - lt, 0, None), axis=2)
    area = lambda x: np.prod(np.clip(x[:, 2:] - x[:, :2], 0, None), axis=1)  # noqa: E731
    return inter / np.maximum(area(a)[:, None] + area(b)[None, :] - inter, 1e-9)


def frame_agreement(a: tuple, b: tuple, iou: float = AGREEMENT_IOU) -> tuple[int, int]:
    """Detections ``(boxes, states)`` of two runtimes on one frame -> (matched pairs, detections of both).

    Pairs are matched one to one, highest IoU first, when they have the same state and IoU >= ``iou``.
    """
    (ba, sa), (bb, sb) = a, b
    if len(ba) == 0 or len(bb) == 0:
        return 0, len(ba) + len(bb)
    m = _iou(np.asarray(ba, np.float64), np.asarray(bb, np.float64))
    m[np.asarray(sa)[:, None] != np.asarray(sb)[None, :]] = 0.0
    pairs = 0
    while m.size and m.max() >= iou:
        i, j = np.unravel_index(int(np.argmax(m)), m.shape)
        m[i, :], m[:, j] = 0.0, 0.0
        pairs += 1
    return pairs, len(ba) + len(bb)


def agreement(records_a, records_b, threshold: float, iou: float = AGREEMENT_IOU) -> dict:
    """Per-frame detection agreement of two runs' metric records (same frames, same order)."""
    fractions, pairs, total = [], 0, 0
    for ra, rb in zip(records_a, records_b, strict=True):
        ka, kb = ra.det_scores >= threshold, rb.det_scores >= threshold
        p, n = frame_agreement((ra.det_boxes[ka], ra.det_labels[ka]), (rb.det_boxes[kb], rb.det_labels[kb]), iou)
        fractions.append(1.0 if n == 0 else 2 * p / n)
        pairs, total = pairs + p, total + n
    f = np.asarray(fractions)
    return {
        "agreement": float(f.mean()) if f.size else 1.0,
        "pooled": 1.0 if total == 0 else 2 * pairs / total,
        "frames_identical": float(np.mean(f == 1.0)) if f.size else 1.0,
        "detections": total,
    }


def deployed_threshold(folder: Path) -> float:
    """The recognizer's score threshold: ``metrics.json``'s best-F1 one, at least 0.05 (else 0.3)."""
    try:
        thr = float(json.loads((Path(folder) / "metrics.json").read_text(encoding="utf-8"))["score_threshold"])
    except (OSError, ValueError, KeyError, TypeError):
        thr = 0.3
    return max(0.05, thr)


def _npu_figures(entry: dict, model, folder: Path) -> None:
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


def _backend_figures(entry: dict, model, folder: Path, clips, images, policy, threads, backends) -> None:
    """Timing and mAP per backend, and the int8 emulation against the RKNN simulator."""
    entry["backend_ms"], records = {}, {}
    for backend in backends:
        be = make_backend(backend, model, folder, threads=threads)
        stream = StreamingVitlr(be, model.cfg, score_threshold=0.05)
        entry["backend_ms"][backend] = round(_ms_per_frame(stream, images), 1)
        if backend in MAP_KEYS:
            res, records[backend] = evaluate_stream(StreamingVitlr(be, model.cfg, 0.01, 100), clips, policy)
            entry[MAP_KEYS[backend]] = round(res["map50"], 4)
        if hasattr(be, "release"):
            be.release()
    if "map50_int8" in entry and "map50_fp32" in entry:
        entry["int8_delta_points"] = round(100 * (entry["map50_int8"] - entry["map50_fp32"]), 2)
    if "rknn" in records and "int8" in records:
        thr = deployed_threshold(folder)
        agree = agreement(records["int8"], records["rknn"], thr)
        entry["int8_rknn_agreement"] = round(agree["agreement"], 4)
        entry["int8_rknn_agreement_pooled"] = round(agree["pooled"], 4)
        entry["int8_rknn_frames_identical"] = round(agree["frames_identical"], 4)
        entry["int8_rknn_detections"] = agree["detections"]
        # The same lights with the same states, boxes aside (IoU >= 0.5, the mAP criterion).
        entry["int8_rknn_agreement_iou50"] = round(
            agreement(records["int8"], records["rknn"], thr, 0.5)["agreement"], 4
        )
        if "onnx" in records:  # the float model against the simulator, for scale
            entry["fp32_rknn_agreement"] = round(agreement(records["onnx"], records["rknn"], thr)["agreement"], 4)
        entry["agreement_score_threshold"] = round(thr, 4)
        entry["int8_minus_rknn_map50"] = round(100 * (entry["map50_int8_emulated"] - entry["map50_int8"]), 2)


#: The mAP@0.5 figure each evaluated backend gives.
MAP_KEYS = {"onnx": "map50_fp32", "rknn": "map50_int8", "int8": "map50_int8_emulated"}
BACKENDS = ("torch", "onnx", "rknn", "int8")


def bench_perception(
    models_dir: Path,
    data: str = "data/stld",
    clips: int = 4,
    frames: int = 30,
    threads: int | None = None,
    models=MODELS,
    split: str = "test",
    backends=BACKENDS,
) -> dict:
    chosen = read_clips(data, split)[:clips]
    if not chosen:
        raise TlsimError(
            f"{data} has no {split} split",
            "generate the dataset: python -m tlsim.render.dataset --out data/stld --seed 0",
        )
    images = [load_image(f.path) for c in chosen for f in c.frames][:frames]
    out: dict = {
        "data": data,
        "split": split,
        f"{split}_clips": len(chosen),
        f"{split}_frames": sum(len(c.frames) for c in chosen),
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
        _npu_figures(entry, model, folder)
        _backend_figures(entry, model, folder, chosen, images, policy, threads, backends)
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
