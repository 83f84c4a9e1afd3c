"""The ``int8`` backend: rknn's INT8 graph as a QDQ model in onnxruntime, from the committed parameters.

The reference outputs (``data/vitlr3_rknn_reference.npz``) are the RKNN simulator's head maps on
two streamed windows of committed calibration frames; regenerate them (rknn-toolkit2, about a
minute) with ``python tests/deploy/test_int8.py --regenerate``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch

from tlsim.bench.perception import deployed_threshold, frame_agreement
from tlsim.deploy.int8 import Int8Backend, qdq_model
from tlsim.deploy.int8_params import (
    PARAMS_VERSION,
    Int8ParamsError,
    fold_residual_kernel,
    map_half,
    params_path,
    read_params,
    weight_qparams,
)
from tlsim.deploy.onnx_export import ensure_onnx, export_source, graph_digest
from tlsim.deploy.runtime import OnnxBackend, make_backend
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.model import build_model, load_model_dir, save_model_dir
from tlsim.vitlr.postprocess import Letterbox, decode, maps_to_queries

ROOT = Path(__file__).resolve().parents[2]
MODELS = ROOT / "models"
REFERENCE = Path(__file__).resolve().parent / "data" / "vitlr3_rknn_reference.npz"
#: Calibration windows (models/calib/wNN_f*.jpg) streamed for the reference: glare at 16 m, dark signal at 70 m.
REFERENCE_WINDOWS = (3, 8)
REFERENCE_FRAMES = 3


@pytest.fixture(autouse=True)
def _qdq_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("TLSIM_CACHE", str(tmp_path / "cache"))


@pytest.fixture(scope="module")
def vitlr3():
    model, _ = load_model_dir(MODELS / "vitlr3")
    return model


def _reference_inputs(cfg) -> list[list[np.ndarray]]:
    from tlsim.deploy.rknn_build import frame_input  # lazy: only the reference tests read frames

    return [
        [frame_input(MODELS / "calib" / f"w{w:02d}_f{k}.jpg", cfg) for k in range(REFERENCE_FRAMES)]
        for w in REFERENCE_WINDOWS
    ]


def _stream_maps(backend, cfg, windows) -> tuple[np.ndarray, np.ndarray]:
    """Head maps of each frame of each window, streamed (the first frame stands in for the past)."""
    boxes, logits = [], []
    for xs in windows:
        feats = []
        for x in xs:
            feats.append(backend.backbone(x))
            win = [feats[max(0, len(feats) - 1 - (cfg.frames - 1 - j) * cfg.frame_stride)] for j in range(cfg.frames)]
            b, lg = backend.head(win)
            boxes.append(b[0])
            logits.append(lg[0])
    return np.stack(boxes), np.stack(logits)


def test_committed_params_map_every_rknn_tensor():
    """Every tensor and weight rknn quantizes has its ONNX name; the weights follow rknn's formula."""
    names = sorted(p.parent.parent.name for p in MODELS.glob("*/rknn/int8_params.json"))
    assert {"vitlr1", "vitlr3", "vitlr5"} <= set(names)
    for name in names:
        params = json.loads(params_path(MODELS / name).read_text())
        assert params["version"] == PARAMS_VERSION
        for half in ("backbone", "head"):
            m = params[half]["mapping"]
            assert m["unmatched"] == [], (name, half)
            assert m["matched"] == m["rknn_tensors"]
            assert m["quantized"] + m["fused_unquantized"] + m["constants"] == m["rknn_tensors"]
            assert m["weights_by_formula"] == m["weights_matched"] > 0
        assert params["backbone"]["mapping"]["rknn_tensors"] == 207  # 141 quantized + 66 fused conv outputs
        assert params["head"]["mapping"]["constants"] == 24  # 12 LayerNorms' scale and bias, int8 per tensor


def test_qdq_graph_of_vitlr3_has_rknns_quantization(vitlr3):
    onnx_dir = ensure_onnx(vitlr3, MODELS / "vitlr3")
    params = read_params(MODELS / "vitlr3", onnx_dir)
    counts = {}
    for half in ("backbone", "head"):
        model = qdq_model(onnx_dir / f"{half}.onnx", params[half], params["quant"])
        ops = [n.op_type for n in model.graph.node]
        counts[half] = ops.count("QuantizeLinear")
        assert ops.count("QuantizeLinear") == ops.count("DequantizeLinear")
    # backbone: 141 quantized tensors less 8 max pool / resize / concat outputs already on their input grid;
    # head: everything before the float16 box and state heads
    assert counts == {"backbone": 133, "head": 40}


def test_int8_backend_tracks_the_rknn_simulator(vitlr3):
    """Streamed on committed frames, the emulation's head maps are closer to rknn's than float's are."""
    ref = np.load(REFERENCE)
    windows = _reference_inputs(vitlr3.cfg)
    lines = []
    be = make_backend("int8", vitlr3, MODELS / "vitlr3", threads=2, progress=lines.append)
    assert isinstance(be, Int8Backend) and any("QDQ" in line for line in lines)
    b8, l8 = _stream_maps(be, vitlr3.cfg, windows)
    bf, lf = _stream_maps(OnnxBackend(ensure_onnx(vitlr3, MODELS / "vitlr3"), threads=2), vitlr3.cfg, windows)
    rb, rl = ref["boxes"].astype(np.float32), ref["logits"].astype(np.float32)
    assert b8.shape == rb.shape and l8.shape == rl.shape
    err8, errf = np.abs(l8 - rl).mean(), np.abs(lf - rl).mean()
    assert err8 < 0.6 * errf, (err8, errf)
    assert np.abs(b8 - rb).mean() < 0.6 * np.abs(bf - rb).mean()
    # the detections at the deployed threshold: the same lights with the same states
    lb = Letterbox.fit(640, 384, vitlr3.cfg.input_w, vitlr3.cfg.input_h)  # the calibration frames' size
    pairs = total = 0
    for k in range(len(rb)):
        dets = []
        for boxes, logits in ((b8, l8), (rb, rl)):
            qb, ql = maps_to_queries(boxes[k : k + 1], logits[k : k + 1])
            d = decode(qb[0], ql[0], lb, deployed_threshold(MODELS / "vitlr3"), 50, vitlr3.cfg.nms_iou)
            dets.append((d.boxes, d.states))
        p, n = frame_agreement(*dets, iou=0.5)
        pairs, total = pairs + p, total + n
    assert total > 0 and 2 * pairs / total >= 0.9


def _micro_model_dir(tmp_path) -> tuple[object, Path]:
    torch.manual_seed(0)
    model = build_model(VitlrConfig.micro(3)).eval()
    folder = tmp_path / "vitlr3"
    save_model_dir(model, folder)
    model, _ = load_model_dir(folder)
    return model, folder


def test_missing_and_stale_params_name_the_command(tmp_path):
    model, folder = _micro_model_dir(tmp_path)
    with pytest.raises(Int8ParamsError, match=r"int8_params\.json is missing.*tlsim\.deploy\.export --model .* --int8"):
        make_backend("int8", model, folder)
    onnx_dir = ensure_onnx(model, folder)
    good = {
        "version": PARAMS_VERSION,
        "onnx_source": export_source(folder),
        "onnx_graph_sha256": {h: graph_digest(onnx_dir / f"{h}.onnx") for h in ("backbone", "head")},
        "quant": {"algorithm": "normal", "method": "channel"},
    }
    path = params_path(folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({**good, "onnx_graph_sha256": {"backbone": "0" * 64, "head": "0" * 64}}))
    with pytest.raises(Int8ParamsError, match=r"stale: it was extracted from another backbone\.onnx graph.*--int8"):
        make_backend("int8", model, folder)
    path.write_text(json.dumps({**good, "onnx_source": {**good["onnx_source"], "weights_sha256": "0" * 64}}))
    with pytest.raises(Int8ParamsError, match="stale: it was extracted from other weights"):
        read_params(folder, onnx_dir)
    path.write_text(json.dumps({k: v for k, v in good.items() if k != "onnx_source"}))
    with pytest.raises(Int8ParamsError, match="unreadable.*onnx_source"):
        read_params(folder, onnx_dir)
    path.write_text(json.dumps({**good, "quant": {"head_fp16": "outputs"}}))
    with pytest.raises(Int8ParamsError, match="stale: it was extracted for quantization"):
        read_params(folder, onnx_dir)
    path.write_text(json.dumps({**good, "version": PARAMS_VERSION + 1}))
    with pytest.raises(Int8ParamsError, match="version"):
        read_params(folder, onnx_dir)
    path.write_text("{not json")
    with pytest.raises(Int8ParamsError, match="unreadable"):
        read_params(folder, onnx_dir)
    assert "\n" not in str(Int8ParamsError("a\nb", "c"))


def test_graph_digest_ignores_float_bits_but_not_structure(tmp_path):
    """Exports on two CPUs differ in the folded weights' last bits; the params stay valid on both."""
    model, folder = _micro_model_dir(tmp_path)
    path = ensure_onnx(model, folder) / "head.onnx"
    digest = graph_digest(path)
    proto = onnx.load(str(path))
    init = next(i for i in proto.graph.initializer if i.data_type == onnx.TensorProto.FLOAT and i.dims)
    values = onnx.numpy_helper.to_array(init)
    init.CopyFrom(onnx.numpy_helper.from_array(np.nextafter(values, np.float32(np.inf)), init.name))
    onnx.save(proto, str(tmp_path / "ulp.onnx"))
    assert (tmp_path / "ulp.onnx").read_bytes() != path.read_bytes()
    assert graph_digest(tmp_path / "ulp.onnx") == digest
    proto.graph.node[0].name += "_renamed"
    onnx.save(proto, str(tmp_path / "renamed.onnx"))
    assert graph_digest(tmp_path / "renamed.onnx") != digest
    init.dims[0] += 1
    onnx.save(proto, str(tmp_path / "reshaped.onnx"))
    assert graph_digest(tmp_path / "reshaped.onnx") not in (digest, graph_digest(tmp_path / "renamed.onnx"))


def test_committed_params_hold_for_this_machines_export():
    """The committed files name the weights and graphs of the exports made here, whatever the CPU."""
    for name in ("vitlr1", "vitlr3", "vitlr5"):
        model, _ = load_model_dir(MODELS / name)
        read_params(MODELS / name, ensure_onnx(model, MODELS / name))


def test_rknn_names_map_onto_the_onnx_graph(vitlr3):
    """rknn's renamings and fusions, on the real vitlr3 head graph: X_int8, exNorm's #1, folded adds."""
    from onnx import numpy_helper  # lazy: only this test reads initializers

    onnx_dir = ensure_onnx(vitlr3, MODELS / "vitlr3")
    graph = onnx.load(str(onnx_dir / "head.onnx"))
    inits = {t.name: numpy_helper.to_array(t) for t in graph.graph.initializer}
    dw = "head.decoder.0.sim_dw.weight"
    s_fold, z_fold = weight_qparams(fold_residual_kernel(inits[dw]))
    s_q, z_q = weight_qparams(inits["head.query_in.weight"])
    raw = {
        "tensors": {
            "feat_0_int8": [0.07, -124, False],
            "/encoder/encoder.0/norm/LayerNormalization#1": [0.05, 3, False],
            "/encoder/encoder.0/pw1/Conv_output_0": [0.1, 0, True],
            "head.encoder.0.norm.weight": [0.004, -128, False],
            "/decoder.0/Add_output_0": [0.2, 1, False],
            "logits_int8": [0.1, 10, False],
            "/no/such/tensor": [0.1, 0, False],
        },
        "float16": ["logits_int8"],
        "convs": [
            ["/decoder.0/Add_output_0", dw + "_new"],
            ["/Add_1_output_0", "head.query_in.weight"],
            ["logits_int8", "head.cls_head.weight"],
        ],
        "weights": {
            dw + "_new": [s_fold.tolist(), z_fold.tolist()],
            "head.query_in.weight": [(s_q * 1.01).tolist(), z_q.tolist()],  # off the formula: kept explicitly
            "head.cls_head.weight": [[1.0], [0]],
        },
    }
    out = map_half(graph, raw)
    assert out["renamed"] == {
        "feat_0_int8": "feat_0",
        "/encoder/encoder.0/norm/LayerNormalization#1": "/encoder/encoder.0/norm/Transpose_1_output_0",
        "logits_int8": "logits",
    }
    assert set(out["activations"]) == {
        "feat_0",
        "/encoder/encoder.0/norm/Transpose_1_output_0",
        "/decoder.0/Add_output_0",
        "logits",
    }
    assert out["fused"] == ["/encoder/encoder.0/pw1/Conv_output_0"]
    assert out["constants"] == {"head.encoder.0.norm.weight": [0.004, -128]}
    assert out["float16"] == ["logits"]
    assert out["folds"] == [
        ["residual", "/decoder.0/sim_dw/Conv", "/decoder.0/Add"],
        ["bias", "/query_in/Conv", "/Add_1"],
    ]
    assert out["weights"] == sorted([dw, "head.query_in.weight"])  # the float16 cls head is left float
    assert list(out["weight_overrides"]) == ["head.query_in.weight"]
    assert out["mapping"]["unmatched"] == ["/no/such/tensor"]


def regenerate() -> None:  # pragma: no cover -- needs rknn-toolkit2; run by hand
    """Build the vitlr3 RKNN simulator and write the reference head maps (float16: rknn's outputs are)."""
    from tlsim.deploy.rknn_build import RknnBackend  # lazy: only the regeneration builds the simulator

    model, _ = load_model_dir(MODELS / "vitlr3")
    be = RknnBackend.build(model, MODELS / "vitlr3", progress=print)
    boxes, logits = _stream_maps(be, model.cfg, _reference_inputs(model.cfg))
    be.release()
    REFERENCE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(REFERENCE, boxes=boxes.astype(np.float16), logits=logits.astype(np.float16))
    print(f"wrote {REFERENCE} ({REFERENCE.stat().st_size} bytes)")


if __name__ == "__main__" and "--regenerate" in sys.argv:
    regenerate()
