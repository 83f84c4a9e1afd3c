"""ONNX export of ViTLR: parity with torch through the shared post-processing, and the RKNN op set."""

import numpy as np
import onnx
import onnxruntime as ort
import pytest
import torch

from tlsim.deploy.onnx_export import ALLOWED_OPS, export_onnx, op_types
from tlsim.deploy.quant import fp16_spans
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.model import build_model
from tlsim.vitlr.postprocess import Letterbox, decode, maps_to_queries


@pytest.fixture(scope="module")
def micro3():
    torch.manual_seed(0)
    model = build_model(VitlrConfig.micro(frames=3)).eval()
    with torch.no_grad():  # move away from the init so the parity checks see non-trivial maps
        for p in model.parameters():
            p.add_(torch.randn_like(p) * 0.05)
    return model


def test_onnx_export_parity_and_ops(micro3, tmp_path):
    cfg = micro3.cfg
    paths = export_onnx(micro3, tmp_path)
    assert not micro3.training
    x = torch.rand(1, 3, 3, cfg.input_h, cfg.input_w)
    with torch.no_grad():
        feats = [micro3.backbone(x[:, k]) for k in range(3)]
        box_map, logit_map = micro3.temporal_head.forward_maps(feats)
        boxes, logits = micro3(x)
    bb = ort.InferenceSession(str(paths["backbone"]), providers=["CPUExecutionProvider"])
    hd = ort.InferenceSession(str(paths["head"]), providers=["CPUExecutionProvider"])
    feats_ort = [bb.run(None, {"frame": x[:, k].numpy()})[0] for k in range(3)]
    for a, b in zip(feats_ort, feats):
        assert np.abs(a - b.numpy()).max() <= 1e-4
    ob, ol = hd.run(None, {f"feat_{k}": f for k, f in enumerate(feats_ort)})
    assert np.abs(ob - box_map.numpy()).max() <= 1e-4
    assert np.abs(ol - logit_map.numpy()).max() <= 1e-4
    # the shared post-processing gives the same detections from the ONNX maps and from torch
    qb, ql = maps_to_queries(ob, ol)
    assert np.abs(qb - boxes.numpy()).max() <= 1e-4
    lb = Letterbox.fit(cfg.input_w, cfg.input_h, cfg.input_w, cfg.input_h)
    d1, d2 = decode(qb[0], ql[0], lb, 0.0), decode(boxes[0].numpy(), logits[0].numpy(), lb, 0.0)
    assert np.array_equal(d1.states, d2.states) and np.abs(d1.boxes - d2.boxes).max() < 1e-2
    for p in paths.values():
        ops = op_types(p)
        assert ops <= ALLOWED_OPS, f"{p.name}: {sorted(ops - ALLOWED_OPS)}"


def test_detail_path_exports_with_allowed_ops(tmp_path):
    model = build_model(VitlrConfig.micro(3, detail=1)).eval()
    paths = export_onnx(model, tmp_path)
    ops = op_types(paths["backbone"])
    assert ops <= ALLOWED_OPS, sorted(ops - ALLOWED_OPS)
    names = [n.name for n in onnx.load(str(paths["backbone"])).graph.node]
    # the stage scopes the RKNN float16 spans select by survive the second output
    assert any(n.startswith("/darknet/dark2/") for n in names) and any(n.startswith("/detail/") for n in names)
    spans = fp16_spans(paths["backbone"], {"fp16_through": "dark3"})
    assert len(spans) == 1 and "dark3" in spans[0][1]
