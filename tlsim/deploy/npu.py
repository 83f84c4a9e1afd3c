"""An NPU latency model for Rockchip RV1126 / RV1126B, from per-layer op counts.

Per layer of the ONNX graph (after BatchNorm folding, which the RKNN compiler does too), the
time is a roofline plus a fixed cost:

    t_layer = max(MACs / E_kind, bytes / BW) + t_op

* ``E_kind`` is the sustained INT8 multiply-accumulate rate of the layer kind: dense
  convolutions (``E_dense``) and depthwise ones (``E_dense * DEPTHWISE_EFFICIENCY``: a depthwise
  conv feeds one input channel per output, so most of the MAC array idles);
* ``bytes`` are the INT8 activations read and written plus the weights; ``BW`` is the chip's
  effective DRAM bandwidth; element-wise layers (Add, Mul, LayerNorm, Resize, MaxPool, Concat,
  Transpose) are bandwidth-bound by this rule;
* ``t_op`` is the per-layer dispatch cost.

``E_dense`` and ``t_op`` are fitted on RV1126 to Rockchip's published rknn_model_zoo figures
(INT8, 640 x 640, inference only; see ``../shared/DESIGN.md``): yolox_s 15.7 FPS and yolov5n
53.2 FPS. The anchors' graphs are rebuilt from the same YOLOX blocks (:mod:`tlsim.deploy.anchors`):
YOLOX-s exactly (CSPDarknet + PAFPN, depth 0.33, width 0.50, decoupled head) and YOLOv5n as
CSPDarknet + PAFPN at depth 0.33, width 0.25 with its coupled 1 x 1 detect convs (our blocks are
YOLOX's, YOLOv5's C3 differs in detail; the counted GFLOPs are reported next to the published
ones). Two parameters on two anchors fit exactly, so the anchors' in-sample error is zero by
construction; :func:`calibrate` also reports a held-out check (the dense rate fitted on yolox_s
alone, with no per-layer cost, predicting yolov5n), which shows how much the per-layer cost
matters for small models.

Assumptions, not fitted (documented because they move the estimate):

* ``DEPTHWISE_EFFICIENCY = 0.25``;
* effective bandwidth: RV1126 3.2 GB/s (32-bit LPDDR3/DDR3 at a realistic 40 % of peak);
  RV1126B 4.8 GB/s (LPDDR4);
* RV1126B compute = RV1126's x 1.5 (nominal 3.0 vs 2.0 TOPS), same per-layer cost. No published
  RV1126B zoo figures were available here to calibrate on;
* layers kept in float16 by hybrid quantization (``quant.json``) multiply-accumulate at
  ``FP16_MAC_RATIO = 0.25`` of the INT8 rate and move twice the bytes (Rockchip NPUs quote
  INT16/FP16 throughput at a quarter of INT8).
"""

from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

import onnx

from tlsim.deploy.anchors import anchor_graphs
from tlsim.deploy.quant import fp16_nodes

#: Published anchors: model -> RV1126 FPS (rknn_model_zoo, INT8, 640 x 640).
ANCHORS_RV1126_FPS = {"yolox_s": 15.7, "yolov5n": 53.2}
#: Published GFLOPs at 640 x 640 (2 x MACs), to compare with our rebuilt graphs.
ANCHORS_PUBLISHED_GFLOPS = {"yolox_s": 26.8, "yolov5n": 4.5}
DEPTHWISE_EFFICIENCY = 0.25
FP16_MAC_RATIO = 0.25
ELEMENTWISE = frozenset(
    {
        "Add",
        "Mul",
        "LayerNormalization",
        "Resize",
        "MaxPool",
        "Concat",
        "Transpose",
        "Sigmoid",
        "Relu",
        "BatchNormalization",
    }
)
#: Activations the NPU fuses into the preceding conv (no own pass over memory).
FUSED = frozenset({"Relu", "Sigmoid", "Mul"})


@dataclass(frozen=True)
class Layer:
    """One ONNX node's cost: ``kind`` is ``dense``, ``depthwise`` or ``elementwise``."""

    name: str
    op: str
    kind: str
    macs: float
    bytes: float


@dataclass(frozen=True)
class Chip:
    """An NPU's model parameters: rates in MAC/s and B/s, ``t_op_s`` per layer [s]."""

    name: str
    e_dense_macs: float
    bandwidth_bps: float
    t_op_s: float
    depthwise_efficiency: float = DEPTHWISE_EFFICIENCY

    def layer_s(self, layer: Layer, fp16: bool = False) -> float:
        """One layer's time [s]; ``fp16``: kept in float16 (hybrid quantization)."""
        rate = self.e_dense_macs * (self.depthwise_efficiency if layer.kind == "depthwise" else 1.0)
        nbytes = layer.bytes
        if fp16:
            rate, nbytes = rate * FP16_MAC_RATIO, 2.0 * nbytes
        return max(layer.macs / rate if layer.macs else 0.0, nbytes / self.bandwidth_bps) + self.t_op_s

    def latency_s(self, layers, fp16=lambda name: False) -> float:
        """Estimated latency of one inference of ``layers`` [s]; ``fp16(name)``: which run in float16."""
        return float(sum(self.layer_s(layer, fp16(layer.name)) for layer in layers))


BANDWIDTH_BPS = {"rv1126": 3.2e9, "rv1126b": 4.8e9}
COMPUTE_RATIO_RV1126B = 1.5


def _shape_map(model) -> dict:
    inferred = onnx.shape_inference.infer_shapes(model)
    shapes = {}
    for vi in list(inferred.graph.value_info) + list(inferred.graph.input) + list(inferred.graph.output):
        dims = [d.dim_value for d in vi.type.tensor_type.shape.dim]
        shapes[vi.name] = dims
    for init in inferred.graph.initializer:
        shapes[init.name] = list(init.dims)
    return shapes


def onnx_layers(path: str | os.PathLike) -> list[Layer]:
    """Per-node costs of an ONNX graph (static shapes), INT8 activations and weights."""
    model = onnx.load(str(path))
    shapes = _shape_map(model)
    inits = {i.name for i in model.graph.initializer}
    numel = lambda name: float(math.prod(shapes.get(name, [0])))  # noqa: E731
    layers = []
    for node in model.graph.node:
        if node.op_type in ("Constant", "Identity"):
            continue
        act_in = sum(numel(n) for n in node.input if n and n not in inits)
        weights = sum(numel(n) for n in node.input if n in inits)
        act_out = sum(numel(n) for n in node.output)
        if node.op_type == "Conv":
            w = shapes[node.input[1]]  # (cout, cin / groups, kh, kw)
            group = next((a.i for a in node.attribute if a.name == "group"), 1)
            macs = act_out * w[1] * w[2] * w[3]
            kind = "depthwise" if group > 1 and w[1] == 1 else "dense"
            layers.append(Layer(node.name, node.op_type, kind, macs, act_in + act_out + weights))
        elif node.op_type in FUSED:
            continue
        else:
            layers.append(Layer(node.name, node.op_type, "elementwise", 0.0, act_in + act_out + weights))
    return layers


def summarize(layers) -> dict:
    """MAC and byte totals by kind (GMAC, MB) and the layer count."""
    out = {"layers": len(layers)}
    for kind in ("dense", "depthwise", "elementwise"):
        sel = [layer for layer in layers if layer.kind == kind]
        out[f"{kind}_gmac"] = sum(layer.macs for layer in sel) / 1e9
        out[f"{kind}_mb"] = sum(layer.bytes for layer in sel) / 1e6
    return out


def _fit(anchor_layers: dict[str, list], bandwidth: float) -> tuple[float, float]:
    """(E_dense, t_op) such that both RV1126 anchors are met exactly (bisection on E)."""
    targets = {k: 1.0 / fps for k, fps in ANCHORS_RV1126_FPS.items()}
    a, b = "yolox_s", "yolov5n"

    def t_op_for(e: float, name: str) -> float:
        chip = Chip("rv1126", e, bandwidth, 0.0)
        return (targets[name] - chip.latency_s(anchor_layers[name])) / len(anchor_layers[name])

    lo, hi = 1e9, 1e14
    for _ in range(200):  # the two anchors' implied t_op agree at the fitted rate
        mid = math.sqrt(lo * hi)
        if t_op_for(mid, a) > t_op_for(mid, b):
            hi = mid
        else:
            lo = mid
    e = math.sqrt(lo * hi)
    return e, max(0.0, t_op_for(e, a))


@dataclass(frozen=True)
class Calibration:
    """The fitted chips and how well they meet the anchors."""

    chips: dict
    anchors: dict

    def chip(self, name: str) -> Chip:
        return self.chips[name]


_CACHE: dict = {}


def calibrate() -> Calibration:
    """Fit the model to the anchors (cached per process; exports two small ONNX graphs once)."""
    if "cal" in _CACHE:
        return _CACHE["cal"]
    with tempfile.TemporaryDirectory() as tmp:
        layers = {k: onnx_layers(p) for k, p in anchor_graphs(tmp).items()}
    e, t_op = _fit(layers, BANDWIDTH_BPS["rv1126"])
    rv1126 = Chip("rv1126", e, BANDWIDTH_BPS["rv1126"], t_op)
    rv1126b = replace(
        rv1126, name="rv1126b", e_dense_macs=e * COMPUTE_RATIO_RV1126B, bandwidth_bps=BANDWIDTH_BPS["rv1126b"]
    )
    # Held-out check: fitted on yolox_s alone with no per-layer cost, predicting yolov5n.
    solo_e = (
        sum(layer.macs for layer in layers["yolox_s"] if layer.kind != "elementwise") * ANCHORS_RV1126_FPS["yolox_s"]
    )
    solo = Chip("rv1126", solo_e, BANDWIDTH_BPS["rv1126"], 0.0)
    anchors = {}
    for name, fps in ANCHORS_RV1126_FPS.items():
        est = 1.0 / rv1126.latency_s(layers[name])
        s = summarize(layers[name])
        anchors[name] = {
            "published_fps": fps,
            "model_fps": est,
            "error_pct": 100.0 * (est - fps) / fps,
            "counted_gflops": 2 * (s["dense_gmac"] + s["depthwise_gmac"]),
            "published_gflops": ANCHORS_PUBLISHED_GFLOPS[name],
            "layers": s["layers"],
        }
    held = 1.0 / solo.latency_s(layers["yolov5n"])
    anchors["held_out_yolov5n_from_yolox_s"] = {
        "published_fps": ANCHORS_RV1126_FPS["yolov5n"],
        "model_fps": held,
        "error_pct": 100.0 * (held - 53.2) / 53.2,
    }
    _CACHE["cal"] = Calibration({"rv1126": rv1126, "rv1126b": rv1126b}, anchors)
    return _CACHE["cal"]


def model_layers(onnx_dir: str | os.PathLike) -> dict[str, list]:
    """The layers of a ViTLR export: ``{"backbone": [...], "head": [...]}``."""
    onnx_dir = Path(onnx_dir)
    return {"backbone": onnx_layers(onnx_dir / "backbone.onnx"), "head": onnx_layers(onnx_dir / "head.onnx")}


def estimate(
    onnx_dir: str | os.PathLike, frames: int, chip: str = "rv1126", streaming: bool = True, quant: dict | None = None
) -> dict:
    """Per-frame NPU latency of a ViTLR export on ``chip``.

    Streaming runs one backbone pass plus the head per frame (the other n - 1 frames' features
    are cached); otherwise n backbone passes plus the head. ``quant``: the build's settings
    (``models/<name>/rknn/quant.json``), whose hybrid float16 layers cost more.

    Returns:
        ``{"ms", "fps", "backbone_ms", "head_ms"}``.
    """
    cal = calibrate()
    c = cal.chip(chip)
    parts = model_layers(onnx_dir)
    onnx_dir = Path(onnx_dir)
    bb_fp16 = fp16_nodes(onnx_dir / "backbone.onnx", quant or {})
    hd_fp16 = fp16_nodes(onnx_dir / "head.onnx", quant or {})
    bb = c.latency_s(parts["backbone"], bb_fp16.__contains__)
    hd = c.latency_s(parts["head"], hd_fp16.__contains__)
    total = bb * (1 if streaming else frames) + hd
    return {"ms": 1e3 * total, "fps": 1.0 / total, "backbone_ms": 1e3 * bb, "head_ms": 1e3 * hd}
