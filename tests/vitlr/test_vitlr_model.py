"""ViTLR shapes, the backbone/temporal-head split, configs, model folders, --init and decoding
(the ONNX parity checks are tests/deploy/test_onnx_export.py)."""

import json

import numpy as np
import pytest
import torch

from tlsim.errors import ConfigError
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.model import build_model, count_flops, count_parameters, load_model_dir, save_model_dir
from tlsim.vitlr.postprocess import Letterbox, decode
from tlsim.vitlr.transfer import init_from


@pytest.fixture(scope="module")
def micro3():
    torch.manual_seed(0)
    model = build_model(VitlrConfig.micro(frames=3)).eval()
    with torch.no_grad():  # move away from the init so the parity checks see non-trivial maps
        for p in model.parameters():
            p.add_(torch.randn_like(p) * 0.05)
    return model


def test_shapes_and_split(micro3):
    cfg = micro3.cfg
    assert cfg.query_grid == (6, 10) and cfg.num_queries == 60 and cfg.feature_size == (12, 20)
    x = torch.rand(2, 3, 3, cfg.input_h, cfg.input_w)
    with torch.no_grad():
        boxes, logits = micro3(x)
        assert boxes.shape == (2, 60, 4) and logits.shape == (2, 60, cfg.num_states + 1)
        assert ((boxes[..., 2:] > 0) & (boxes[..., 2:] < 2)).all()
        feats = [micro3.backbone(x[:, k]) for k in range(3)]
        assert feats[0].shape == (2, cfg.feature_channels, 12, 20)
        b2, l2 = micro3.temporal_head(feats)  # list of cached per-frame features
        b3, l3 = micro3.temporal_head(torch.stack(feats, 1))  # or stacked
    assert torch.allclose(boxes, b2, atol=1e-6) and torch.allclose(logits, l3, atol=1e-6)
    assert torch.allclose(b2, b3) and torch.allclose(l2, l3)


def test_past_grad_changes_cost_not_values(micro3):
    # (in eval mode: in training mode BatchNorm sees the past and current frames as two batches)
    x = torch.rand(1, 3, 3, 96, 160)
    b1, _ = micro3(x, past_grad=True)
    b2, _ = micro3(x, past_grad=False)
    assert torch.allclose(b1, b2, atol=1e-6)
    micro3.zero_grad()
    b2.sum().backward()
    g_no_past = micro3.backbone.stems[0][0].weight.grad.clone()
    micro3.zero_grad()
    b1.sum().backward()
    assert not torch.allclose(g_no_past, micro3.backbone.stems[0][0].weight.grad)
    micro3.zero_grad()


def test_all_layers_and_crops(micro3):
    with torch.no_grad():
        outs = micro3(torch.rand(1, 3, 3, 64, 96), all_layers=True)  # a 96 x 64 training crop
    assert len(outs) == micro3.cfg.dec_layers and outs[-1][0].shape == (1, 4 * 6, 4)


def test_frames_configurable():
    for n in (1, 3, 5, 7):
        m = build_model(VitlrConfig.micro(frames=n))
        assert m.temporal_head.proj.dw.in_channels == n * m.cfg.feature_channels
    with pytest.raises(ValueError, match="3 frames"):
        build_model(VitlrConfig.micro(frames=3)).temporal_head([torch.zeros(1, 32, 12, 20)] * 2)


def test_config_validation():
    with pytest.raises(ConfigError, match="input_w=100"):
        VitlrConfig.nano(input_w=100)
    with pytest.raises(ConfigError, match="size 'huge'"):
        VitlrConfig.from_size("huge")
    cfg = VitlrConfig.nano(frames=5)
    assert cfg.name == "vitlr5" and cfg.num_queries == 960 and cfg.states == ("red", "yellow", "green", "off")


def test_nano_size_and_flops():
    m = build_model(VitlrConfig.nano(frames=3))
    assert 0.8e6 < count_parameters(m) < 2e6
    assert 3e9 < count_flops(m) < 7e9
    assert count_flops(m, streaming=True) < count_flops(m)


def test_model_folder_roundtrip(micro3, tmp_path):
    save_model_dir(micro3, tmp_path / "m", {"policy": {"min_visibility": 0.2, "min_box_px": 2.0}})
    model, meta = load_model_dir(tmp_path / "m")
    assert meta["model"]["frames"] == 3 and meta["policy"]["min_visibility"] == 0.2
    x = torch.rand(1, 3, 3, 96, 160)
    with torch.no_grad():
        assert torch.allclose(model(x)[1], micro3(x)[1])
    assert (tmp_path / "m" / "weights.pt").stat().st_size < 20e6


def test_model_folder_errors(tmp_path):
    with pytest.raises(ConfigError, match="no config.json"):
        load_model_dir(tmp_path)
    (tmp_path / "config.json").write_text(json.dumps({"model": {"frames": 3, "widht": 1}}))
    (tmp_path / "weights.pt").write_bytes(b"junk")
    with pytest.raises(ConfigError, match="widht"):
        load_model_dir(tmp_path)
    (tmp_path / "config.json").write_text(json.dumps({"model": {"size": "micro", "input_w": 160, "input_h": 96}}))
    with pytest.raises(ConfigError, match="cannot load weights"):
        load_model_dir(tmp_path)


def test_letterbox_and_decode():
    lb = Letterbox.fit(2048, 1024, 640, 384)
    assert lb.scale == pytest.approx(0.3125)
    img = np.full((1024, 2048, 3), 200, np.uint8)
    out = lb.apply(img)
    assert out.shape == (384, 640, 3) and out[319, 0, 0] == 200 and out[321, 0, 0] == 0
    # one query at input (320, 192) with a 10 x 20 px box, state 2
    boxes = np.array([[0.5, 0.5, 10 / 640, 20 / 384]], np.float32)
    logits = np.array([[-5.0, -5.0, 3.0, -5.0, 0.0]], np.float32)
    d = decode(boxes, logits, lb)
    assert d.states.tolist() == [2] and d.scores[0] == pytest.approx(1 / (1 + np.exp(-3.0)), rel=1e-5)
    assert d.boxes[0] == pytest.approx(np.array([315, 182, 325, 202]) / 0.3125, rel=1e-4)


def _perturbed_model(frames: int, seed: int):
    """A micro ViTLR in eval mode with random (non-default) weights and BatchNorm statistics."""
    import torch

    from tlsim.vitlr.config import VitlrConfig
    from tlsim.vitlr.model import build_model

    torch.manual_seed(seed)
    model = build_model(VitlrConfig.micro(frames)).eval()
    with torch.no_grad():
        for p in model.parameters():
            p.add_(0.05 * torch.randn_like(p))
        for m in model.modules():
            if isinstance(m, torch.nn.BatchNorm2d):
                m.running_mean.uniform_(-0.2, 0.2)
                m.running_var.uniform_(0.5, 1.5)
    return model


def test_init_from_inflates_a_single_frame_model_exactly():
    """ViTLR-1 -> ViTLR-5 inflation: on 5 identical frames the new model equals the source."""
    import torch

    from tlsim.vitlr.config import VitlrConfig
    from tlsim.vitlr.model import build_model
    from tlsim.vitlr.transfer import init_from

    src = _perturbed_model(1, seed=0)
    dst = build_model(VitlrConfig.micro(5))
    assert init_from(dst, src.state_dict(), 1) == []
    dst.eval()
    x = torch.rand(2, 1, 3, 96, 160)
    with torch.no_grad():
        b1, l1 = src(x)
        b5, l5 = dst(x.repeat(1, 5, 1, 1, 1))
    torch.testing.assert_close(b5, b1, atol=1e-5, rtol=1e-4)
    torch.testing.assert_close(l5, l1, atol=1e-4, rtol=1e-4)


def test_init_from_extends_a_three_frame_model_exactly():
    """ViTLR-3 -> ViTLR-5 extension: on any 5 frames the new model equals the source on the newest 3."""
    import torch

    from tlsim.vitlr.config import VitlrConfig
    from tlsim.vitlr.model import build_model
    from tlsim.vitlr.transfer import init_from

    src = _perturbed_model(3, seed=1)
    dst = build_model(VitlrConfig.micro(5))
    assert init_from(dst, src.state_dict(), 3) == []
    dst.eval()
    x = torch.rand(2, 5, 3, 96, 160)  # five different frames, oldest first
    with torch.no_grad():
        b3, l3 = src(x[:, 2:])
        b5, l5 = dst(x)
        # the older two frames carry zero pointwise weights: they do not move the output yet ...
        b5b, l5b = dst(torch.cat([torch.rand(2, 2, 3, 96, 160), x[:, 2:]], 1))
    torch.testing.assert_close(b5, b3, atol=1e-5, rtol=1e-4)
    torch.testing.assert_close(l5, l3, atol=1e-4, rtol=1e-4)
    torch.testing.assert_close(b5b, b5, atol=1e-5, rtol=1e-4)
    # ... but they get a gradient, so training learns to use them
    dst.train()
    boxes, logits = dst(x)
    (boxes.sum() + logits.sum()).backward()
    pw = dst.temporal_head.proj.pw.weight
    c = pw.shape[1] // 5
    assert float(pw.grad[:, : 2 * c].abs().sum()) > 0


def test_frame_mapping_inflates_extends_and_reduces():
    from tlsim.errors import ConfigError
    from tlsim.vitlr.transfer import frame_mapping

    assert frame_mapping(1, 3) == [(0, (0,), 1 / 3)] * 3
    assert frame_mapping(3, 5) == [(0, (), 1.0), (0, (), 1.0), (0, (0,), 1.0), (1, (1,), 1.0), (2, (2,), 1.0)]
    assert frame_mapping(3, 3) == [(0, (0,), 1.0), (1, (1,), 1.0), (2, (2,), 1.0)]
    assert frame_mapping(3, 1) == [(2, (0, 1, 2), 1.0)]
    assert frame_mapping(5, 3) == [(2, (0, 1, 2), 1.0), (3, (3,), 1.0), (4, (4,), 1.0)]
    with pytest.raises(ConfigError, match="cannot map"):
        frame_mapping(0, 3)


def test_init_from_reduces_a_three_frame_model():
    """ViTLR-3 -> ViTLR-1: the pointwise blocks are summed; exact on a static scene where the
    frames' per-channel tensors agree (the general case is a starting point for fine-tuning)."""
    import torch

    from tlsim.vitlr.config import VitlrConfig
    from tlsim.vitlr.model import build_model
    from tlsim.vitlr.transfer import init_from

    src = _perturbed_model(3, seed=2)
    state = src.state_dict()
    for key in [k for k in state if k.startswith(("temporal_head.proj.dw.", "temporal_head.proj.bn."))]:
        if state[key].dim() >= 1:  # make every frame's per-channel tensors the newest frame's
            newest = state[key].chunk(3, 0)[2]
            state[key] = torch.cat([newest] * 3, 0)
    src.load_state_dict(state)
    dst = build_model(VitlrConfig.micro(1))
    assert init_from(dst, src.state_dict(), 3) == []
    dst.eval()
    pw = src.temporal_head.proj.pw.weight.detach()
    torch.testing.assert_close(dst.temporal_head.proj.pw.weight.detach(), sum(pw.chunk(3, 1)))
    x = torch.rand(2, 1, 3, 96, 160)
    with torch.no_grad():
        b3, l3 = src(x.repeat(1, 3, 1, 1, 1))
        b1, l1 = dst(x)
    torch.testing.assert_close(b1, b3, atol=1e-5, rtol=1e-4)
    torch.testing.assert_close(l1, l3, atol=1e-4, rtol=1e-4)


def test_spp_cascade_is_exactly_the_5_9_13_pools():
    from tlsim.vitlr.blocks import SPPBottleneck

    torch.manual_seed(0)
    spp = SPPBottleneck(32, 32).eval()
    x = torch.randn(2, 32, 12, 20)
    with torch.no_grad():
        h = spp.conv1(x)
        parallel = spp.conv2(torch.cat([h] + [torch.nn.functional.max_pool2d(h, k, 1, k // 2) for k in (5, 9, 13)], 1))
        assert torch.equal(spp(x), parallel)
    with pytest.raises(ValueError, match="5, 9, 13"):
        SPPBottleneck(32, 32, kernels=(5, 7))


def test_decode_nms_drops_same_state_duplicates_only():
    lb = Letterbox.fit(640, 384, 640, 384)
    box = [0.5, 0.5, 20 / 640, 40 / 384]
    nudged = [0.5 + 1 / 640, 0.5, 20 / 640, 40 / 384]  # IoU with box ~0.9
    apart = [0.2, 0.5, 20 / 640, 40 / 384]
    boxes = np.array([box, nudged, nudged, apart], np.float32)
    logits = np.full((4, 5), -5.0, np.float32)
    logits[0, 0], logits[1, 0], logits[2, 2], logits[3, 0] = 3.0, 2.0, 1.0, 0.5  # red, red dup, green, red apart
    off = decode(boxes, logits, lb, 0.0)
    assert off.states.tolist() == [0, 0, 2, 0]  # the default keeps the set prediction as is
    on = decode(boxes, logits, lb, 0.0, nms_iou=0.6)
    assert on.states.tolist() == [0, 2, 0] and on.queries.tolist() == [0, 2, 3]
    assert decode(boxes, logits, lb, 0.0, max_detections=2, nms_iou=0.6).queries.tolist() == [0, 2]


def test_nms_iou_is_validated():
    from tlsim.errors import ConfigError
    from tlsim.vitlr.config import VitlrConfig

    with pytest.raises(ConfigError, match="nms_iou"):
        VitlrConfig.micro(1, nms_iou=1.0)


def test_detail_path_starts_exact_and_learns():
    """A model with the stride-4 detail path, initialised from one without it, computes the same
    output; the path's zero last conv still gets a gradient, so training can open it."""
    src = _perturbed_model(3, seed=3)
    dst = build_model(VitlrConfig.micro(3, detail=1))
    assert dst.backbone.detail is not None and src.backbone.detail is None
    assert init_from(dst, src.state_dict(), 3) == []
    dst.eval()
    x = torch.rand(2, 3, 3, 96, 160)
    with torch.no_grad():
        torch.testing.assert_close(dst(x)[0], src(x)[0])
    boxes, logits = dst(x)
    (boxes.square().sum() + logits.square().sum()).backward()
    last = dst.backbone.detail[-1]
    assert last.weight.grad.abs().sum() > 0
    with torch.no_grad():
        for p in dst.backbone.detail.parameters():
            p.normal_(0, 0.3)
        f_dst, f_src = dst.backbone(x[:, -1]), src.backbone(x[:, -1])
        assert (f_dst - f_src).abs().max() > 0.1 * f_src.abs().max()  # opened, the path shows


def test_detail_is_validated():
    with pytest.raises(ConfigError, match="detail=2"):
        VitlrConfig.micro(3, detail=2)
