"""The deployed ViTLR: ONNX export, streaming runtime on torch/onnx/rknn, NPU timing, recognizer."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from tlsim.deploy.onnx_export import ALLOWED_OPS, OPSET, check_onnx, ensure_onnx, export_onnx
from tlsim.deploy.runtime import OnnxBackend, StreamingVitlr, TorchBackend, make_backend
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.data import frame_window, load_image, read_stld
from tlsim.vitlr.model import build_model, save_model_dir
from tlsim.vitlr.postprocess import Letterbox, decode, to_input


def _model(frames=3, seed=0, **kw):
    torch.manual_seed(seed)
    model = build_model(VitlrConfig.micro(frames, **kw)).eval()
    # Untrained box heads start at zero, a constant output that rknn folds away: perturb them
    # so the graph is what a trained model's is.
    with torch.no_grad():
        for p in model.parameters():
            p.add_(0.02 * torch.randn_like(p))
    return model


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("models") / "vitlr3"
    save_model_dir(_model(), folder)
    return folder


def _clip_images(stld_root, n=30):
    """n frames: the synthetic clips' frames back to back (a 30-frame stream)."""
    frames = [f for c in read_stld(stld_root, "train") for f in c.frames]
    return [load_image(f.path) for f in frames[:n]]


def test_onnx_matches_torch_and_uses_rknn_ops(model_dir):
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    export_onnx(model, model_dir / "onnx")
    check = check_onnx(model, model_dir / "onnx")
    assert check["backbone_max_abs_diff"] <= 1e-4
    assert check["head_max_abs_diff"] <= 1e-4
    assert set(check["ops"]["backbone"]) | set(check["ops"]["head"]) <= ALLOWED_OPS


@pytest.mark.parametrize("backend", ["torch", "onnx"])
def test_streaming_matches_the_full_model_on_a_30_frame_clip(stld_root, model_dir, backend):
    """The ring buffer of cached backbone features gives the full model's output at every frame."""
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    cfg = model.cfg
    images = _clip_images(stld_root, 30)
    assert len(images) == 30
    be = make_backend(backend, model, model_dir)
    stream = StreamingVitlr(be, cfg, score_threshold=0.0, max_detections=10**6)
    lb = Letterbox.fit(images[0].shape[1], images[0].shape[0], cfg.input_w, cfg.input_h)
    x_all = torch.from_numpy(to_input(np.stack([lb.apply(im) for im in images])))
    for t, image in enumerate(images):
        got = stream.push(image)
        window = x_all[frame_window(t, cfg.frames, cfg.frame_stride)][None]
        with torch.no_grad():
            boxes, logits = model(window)
        want = decode(boxes[0].numpy(), logits[0].numpy(), lb, 0.0, 10**6)
        order_got, order_want = np.argsort(got.queries), np.argsort(want.queries)
        np.testing.assert_array_equal(got.queries[order_got], want.queries[order_want])
        np.testing.assert_allclose(got.scores[order_got], want.scores[order_want], atol=1e-4)
        np.testing.assert_allclose(got.boxes[order_got], want.boxes[order_want], atol=1e-2)


def test_stream_reset_forgets_history(stld_root, model_dir):
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    images = _clip_images(stld_root, 4)
    stream = StreamingVitlr(TorchBackend(model), model.cfg, score_threshold=0.0, max_detections=10**6)
    first = stream.push(images[3])
    for im in images[:3]:
        stream.push(im)
    stream.reset()
    again = stream.push(images[3])
    np.testing.assert_allclose(first.scores, again.scores, atol=1e-6)


def test_encoding_ahead_in_a_thread_gives_the_pushed_detections(stld_root, model_dir):
    """The recognition worker's two stages: backbones a frame ahead in a thread, heads in order."""
    from concurrent.futures import ThreadPoolExecutor

    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    images = _clip_images(stld_root, 12)
    images[6] = np.ascontiguousarray(images[6][:, ::2])  # a new frame size restarts the history
    pushed = StreamingVitlr(OnnxBackend(ensure_onnx(model, model_dir)), model.cfg, score_threshold=0.0)
    staged = StreamingVitlr(OnnxBackend(ensure_onnx(model, model_dir)), model.cfg, score_threshold=0.0)
    want = [pushed.push(im) for im in images]
    with ThreadPoolExecutor(1) as pool:
        futures = [pool.submit(staged.encode, im) for im in images]
        got = [staged.finish(f.result()) for f in futures]
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g.queries, w.queries)
        np.testing.assert_array_equal(g.scores, w.scores)
        np.testing.assert_array_equal(g.boxes, w.boxes)
    assert any(len(w.scores) for w in want)


def test_stream_rejects_a_wrong_frame(model_dir):
    from tlsim.errors import ConfigError
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    stream = StreamingVitlr(TorchBackend(model), model.cfg)
    with pytest.raises(ConfigError, match="uint8 RGB"):
        stream.push(np.zeros((96, 160), dtype=np.float32))


def test_rknn_int8_simulator_runs_and_tracks_float(stld_root, model_dir):
    """The real rknn-toolkit2 INT8 build for rv1126b, calibrated on the committed set."""
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    lines = []
    be = make_backend("rknn", model, model_dir, progress=lines.append)
    assert any("simulator ready" in line for line in lines)
    ref = OnnxBackend(model_dir / "onnx")
    images = _clip_images(stld_root, 3)
    lb = Letterbox.fit(images[0].shape[1], images[0].shape[0], model.cfg.input_w, model.cfg.input_h)
    xs = [to_input(lb.apply(im))[None] for im in images]
    f_int8 = [be.backbone(x) for x in xs]
    f_ref = [ref.backbone(x) for x in xs]
    assert f_int8[0].shape == f_ref[0].shape
    cos = float(np.dot(f_int8[0].ravel(), f_ref[0].ravel()) / (np.linalg.norm(f_int8[0]) * np.linalg.norm(f_ref[0])))
    assert cos > 0.95
    b8, l8 = be.head(f_ref)
    bf, lf = ref.head(f_ref)
    assert b8.shape == bf.shape and l8.shape == lf.shape
    assert np.abs(b8 - bf).mean() < 0.05
    be.release()


def test_npu_model_meets_its_anchors_and_the_cache_bounds_cost(tmp_path):
    from tlsim.deploy import npu

    cal = npu.calibrate()
    for name in ("yolox_s", "yolov5n"):
        assert abs(cal.anchors[name]["error_pct"]) < 1.0
        assert abs(cal.anchors[name]["counted_gflops"] / cal.anchors[name]["published_gflops"] - 1) < 0.1
    assert "held_out_yolov5n_from_yolox_s" in cal.anchors
    assert cal.chip("rv1126b").e_dense_macs > cal.chip("rv1126").e_dense_macs
    ests = {}
    for n in (3, 5):
        model = _model(n)
        export_onnx(model, tmp_path / f"v{n}")
        ests[n] = {s: npu.estimate(tmp_path / f"v{n}", n, "rv1126", streaming=s)["ms"] for s in (True, False)}
        assert ests[n][True] < ests[n][False]
        assert npu.estimate(tmp_path / f"v{n}", n, "rv1126b")["ms"] < ests[n][True]
    assert ests[5][True] <= 1.25 * ests[3][True]


def test_recognizer_from_a_model_folder(stld_root, model_dir):
    from tlsim.recognition.base import Detection
    from tlsim.recognition.factory import make_recognizer
    from tlsim.signals import SignalState

    (model_dir / "metrics.json").write_text(json.dumps({"score_threshold": 0.0}))
    rec = make_recognizer("vitlr3", "onnx", models_dir=model_dir.parent)
    assert rec.name == "vitlr3-onnx"
    assert rec.score_threshold == pytest.approx(0.05)  # the floor
    images = _clip_images(stld_root, 2)
    dets = rec.infer_image(images[0])
    assert all(
        isinstance(d, Detection)
        and d.state in (SignalState.RED, SignalState.YELLOW, SignalState.GREEN, SignalState.OFF)
        for d in dets
    )
    assert all(d.score >= 0.05 for d in dets)
    assert 0 < rec.npu_latency_s("rv1126") < 1.0
    (model_dir / "metrics.json").unlink()


def test_factory_names_missing_weights(tmp_path):
    from tlsim.errors import TlsimError
    from tlsim.recognition.factory import make_recognizer

    with pytest.raises(TlsimError, match="no trained weights"):
        make_recognizer("vitlr5", "onnx", models_dir=tmp_path)


def test_rknn_runs_the_spp_block_exactly_at_the_deployed_resolution(tmp_path):
    """The SPP block, in float on the RKNN simulator, must compute what onnxruntime does.

    rknn-toolkit2 2.5 rewrites a 13x13 max pool that is taller than its map (the deployed
    640 x 384 input gives a 12 x 20 stride-32 map) into pieces that give other values (max abs
    error ~2 on unit-normal inputs): the parallel 5/9/13 pools cost the nano backbone a feature
    cosine of 0.82 on some frames, in float16, before any quantization. The cascade of 5x5 pools
    (:class:`~tlsim.vitlr.blocks.SPPBottleneck`) it runs exactly.
    """
    import onnxruntime as ort
    from rknn.api import RKNN

    from tlsim.deploy.rknn_build import TARGET, _quiet
    from tlsim.vitlr.blocks import SPPBottleneck

    cfg = VitlrConfig.nano(3)
    torch.manual_seed(0)
    spp = SPPBottleneck(16, 16).eval()
    x = torch.randn(1, 16, cfg.input_h // 32, cfg.input_w // 32)
    path = tmp_path / "spp.onnx"
    torch.onnx.export(spp, (x,), str(path), input_names=["x"], output_names=["y"], opset_version=OPSET, dynamo=False)
    ref = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"]).run(None, {"x": x.numpy()})[0]
    with _quiet():
        rk = RKNN(verbose=False)
        rk.config(target_platform=TARGET, optimization_level=3)
        assert rk.load_onnx(str(path)) == 0
        assert rk.build(do_quantization=False) == 0
        assert rk.init_runtime() == 0
        try:
            y = np.asarray(rk.inference(inputs=[x.numpy()], data_format="nchw")[0]).reshape(ref.shape)
        finally:
            rk.release()
    assert np.abs(y - ref).max() < 0.05  # float16 rounding only


def test_rknn_custom_hybrid_keeps_chosen_layers_in_float16(stld_root, model_dir):
    """``fp16_through`` / ``head_fp16``: a real hybrid_quantization_step1/step2 build that tracks
    float at least as well as plain INT8; the NPU model charges its float16 layers."""
    from tlsim.deploy import npu
    from tlsim.deploy.onnx_export import ensure_onnx
    from tlsim.deploy.quant import RknnBuildError, fp16_nodes, fp16_spans
    from tlsim.deploy.rknn_build import RknnBackend
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    folder = ensure_onnx(model, model_dir)
    images = _clip_images(stld_root, 2)
    lb = Letterbox.fit(images[0].shape[1], images[0].shape[0], model.cfg.input_w, model.cfg.input_h)
    xs = [to_input(lb.apply(im))[None] for im in images]
    ref = OnnxBackend(folder)

    def cos(a, b):
        a, b = np.concatenate([x.ravel() for x in a]), np.concatenate([x.ravel() for x in b])
        return float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))

    quant = {"fp16_through": "dark3", "head_fp16": "outputs"}
    bb_spans, hd_spans = fp16_spans(folder / "backbone.onnx", quant), fp16_spans(folder / "head.onnx", quant)
    assert bb_spans[0][0] == "frame" and "dark3" in bb_spans[0][1] and len(bb_spans) == 1
    assert sorted(span[1] for span in hd_spans) == ["boxes", "logits"]
    nodes = fp16_nodes(folder / "backbone.onnx", quant)
    assert any(n.startswith("/darknet/dark2/") for n in nodes) and not any(
        n.startswith("/darknet/dark4/") for n in nodes
    )
    assert any(n.startswith("/box_head/") for n in fp16_nodes(folder / "head.onnx", quant))
    with pytest.raises(RknnBuildError, match="not a backbone stage"):
        fp16_spans(folder / "backbone.onnx", {"fp16_through": "dark9"})
    # fp16_from: the span starts at the stage's input (the previous stage's output), not the frame.
    only3 = {"fp16_from": "dark3", "fp16_through": "dark3"}
    [(start, end)] = fp16_spans(folder / "backbone.onnx", only3)
    assert start.startswith("/darknet/dark2/") and end.startswith("/darknet/dark3/")
    nodes3 = fp16_nodes(folder / "backbone.onnx", only3)
    assert nodes3 and all(n.startswith("/darknet/dark3/") for n in nodes3) and nodes3 < nodes
    with pytest.raises(RknnBuildError, match="does not come before"):
        fp16_spans(folder / "backbone.onnx", {"fp16_from": "dark3", "fp16_through": "dark2"})
    feats = [ref.backbone(xs[0])] * model.cfg.frames
    plain = RknnBackend.build(model, model_dir)
    hybrid = RknnBackend.build(model, model_dir, quant=quant)
    try:
        bf = [ref.backbone(x) for x in xs]
        c_plain, c_hybrid = cos([plain.backbone(x) for x in xs], bf), cos([hybrid.backbone(x) for x in xs], bf)
        assert c_hybrid >= c_plain - 1e-3 and c_hybrid > 0.99
        want = ref.head(feats)
        got = hybrid.head(feats)
        assert [a.shape for a in got] == [a.shape for a in want]
        # Float16 boxes: far finer than INT8's 1/256 steps of the normalised coordinates.
        assert np.abs(got[0] - want[0]).max() < np.abs(plain.head(feats)[0] - want[0]).max() + 1e-6
    finally:
        plain.release()
        hybrid.release()
    est = lambda q: npu.estimate(folder, model.cfg.frames, "rv1126", quant=q)["ms"]  # noqa: E731
    assert est({}) < est({"fp16_through": "stem"}) < est({"fp16_through": "dark2"}) < est({"fp16_through": "dark3"})
    assert est({}) < est({"head_fp16": "outputs"})
    assert est({}) < est(only3) < est({"fp16_through": "dark3"})


def test_onnxruntime_sessions_never_spin_and_follow_omp_num_threads(model_dir, monkeypatch):
    """Every ViTLR session waits without spinning (the loop renders beside it on the same cores)
    and takes its default thread count from OMP_NUM_THREADS, as torch does; the int8 backend's
    options keep its own entries beside these."""
    from tlsim.deploy.int8 import SESSION_CONFIG
    from tlsim.deploy.ort_options import session_options
    from tlsim.vitlr.model import load_model_dir

    model, _ = load_model_dir(model_dir)
    onnx_dir = ensure_onnx(model, model_dir)
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    sessions = [OnnxBackend(onnx_dir)._bb, OnnxBackend(onnx_dir, threads=2)._hd]
    for sess in sessions:
        opts = sess.get_session_options()
        assert opts.get_session_config_entry("session.intra_op.allow_spinning") == "0"
        assert opts.get_session_config_entry("session.inter_op.allow_spinning") == "0"
    assert [s.get_session_options().intra_op_num_threads for s in sessions] == [1, 2]
    monkeypatch.delenv("OMP_NUM_THREADS")
    assert session_options().intra_op_num_threads == 0  # onnxruntime's own default: one per core
    int8 = session_options(None, SESSION_CONFIG)
    assert all(int8.get_session_config_entry(k) == v for k, v in SESSION_CONFIG.items())
