"""ViTLR: the video traffic-light recognition network (Fan et al., "Video-based Traffic Light
Recognition by Rockchip RV1126 for Autonomous Driving").

Structure
---------
The network reads the current frame and the ``n - 1`` frames before it and predicts, for the
current frame, ``m`` boxes with a distribution over ``l`` states plus "no object"::

    frames (B, n, 3, H, W) in [0, 1] RGB, oldest first, the last one is the current frame t
      |  backbone, applied to every frame on its own (a runtime caches its output per frame)
      v
    features n x (B, 2D_f, H/8, W/8)          YOLOX CSPDarknet + PAFPN, levels fused at stride 8,
      |                                       then the YOLOX-style regression and classification
      |                                       branches: F_k = {R_k, C_k} (paper eq. 4)
      |  temporal_head
      v
    Concat over frames -> convolutional projection (CvT: depthwise s x s -> BN -> pointwise)
      -> CNN encoder: ConvNeXt blocks (7x7 depthwise, LayerNorm, 1x1, ReLU, 1x1)
      -> CNN decoder (DECO): query grid (qh, qw), m = qh * qw queries; per layer
           SIM: depthwise conv over the query map + FFN
           CIM: nearest-upsample queries to the feature size, add the encoder map, depthwise
                conv, MaxPool with a fixed kernel (= query stride) back to the query grid, FFN
      -> heads (1x1 convs = per-query FFN): box (cx, cy, w, h) normalised to the input size,
         logits (l + 1), the last one is "no object"

Boxes are predicted relative to each query's cell: ``cx = ref_x + (2 sigmoid(a) - 1) * range``
and ``w = max_box * sigmoid(b) ** 2`` (pixels, then divided by the input size). This keeps the
whole network translation-equivariant with period ``8 * query_stride`` pixels, so it can train
on aligned crops and run on the full frame with the same weights, and it makes a query answer for
the lights near its own cell, which is what lets a DETR-style set predictor converge within a CPU
budget. The decoder's initial queries are the encoder map max-pooled to the query grid plus one
learned embedding shared by all cells (DECO learns a free embedding per query; that would tie a
query to an absolute image position and forbid crop training). A learned embedding of the
position inside the query cell, tiled over the encoder map, gives the pooled queries back the
sub-cell position that max pooling discards. A small training-only head on the encoder map
serves the auxiliary dense loss (:mod:`tlsim.perception.losses`); it is neither run at
inference nor exported.

Ops and shapes (RKNN)
---------------------
Only Conv (incl. depthwise), BatchNorm (folded into Conv on export), LayerNorm (exported as
Transpose -> LayerNormalization -> Transpose, because the NPU's LayerNorm works on the last axis),
ReLU, SiLU (exported as Sigmoid * Mul), nearest Resize with integer scales, MaxPool with fixed
kernels, Concat, Add and Mul. No adaptive pooling, no dynamic shapes, no reshape: the exported
head returns maps ``(B, 4, qh, qw)`` and ``(B, l + 1, qh, qw)``; :mod:`tlsim.perception.postprocess`
flattens them. YOLOX's Focus stem (strided slicing) is replaced by a 3x3 stride-2 conv.

Resolution
----------
The default input is the renderer's full frame, 640 x 384 (W x H), no resizing: in our data
half of the lights are under 5 px wide (a quarter under 3 px, at 100-150 m), so every
down-scaling loses far lights. The decoder reads the stride-8 map (80 x 48), where a 3 px light
still covers part of a cell; the query stride of 2 cells gives a 40 x 24 grid, m = 960 queries,
one per 16 x 16 px, so heads side by side on one mast get separate queries and a query has
little ground to cover when it places a 3 px box (query stride 4, 240 queries of 32 px, learned
~40x slower in a 700-step trial, see tlsim/perception/README.md). Training uses crops of half the
frame (320 x 192) by default; evaluation and deployment run on the full frame with the same
weights (see :class:`tlsim.perception.train.TrainConfig`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from tlsim.errors import ConfigError

#: State sets. "4" is the NTLD set; "6" is DTLD's (and tlsim's SignalState order).
STATE_SETS: dict[str, tuple[str, ...]] = {
    "4": ("red", "yellow", "green", "off"),
    "6": ("red", "yellow", "red_yellow", "green", "off", "unknown"),
}

#: Stride of the feature map the temporal head reads [px].
FEATURE_STRIDE = 8


@dataclass(frozen=True)
class VitlrConfig:
    """Architecture of one ViTLR model. Build one with :meth:`nano`, :meth:`tiny` or :meth:`micro`.

    Attributes:
        name: model name (``models/<name>/``).
        size: the experiment it came from (``nano``, ``tiny``, ``micro``); informational.
        frames: n, the number of frames read (current + n - 1 previous); 1, 3, 5 or 7.
        input_w, input_h: network input size [px]; multiples of ``8 * query_stride`` and of 32.
        depth, width: YOLOX depth and width multipliers of CSPDarknet + PAFPN.
        depthwise: depthwise-separable 3x3 convs in the backbone (YOLOX-nano style).
        feat_dim: D_f, channels of each of the R and C feature maps per frame.
        head_dim: D, channels of the projection, encoder and decoder.
        proj_kernel: s, kernel of the convolutional projection.
        enc_layers: ConvNeXt blocks in the encoder.
        dec_layers: SIM + CIM layers in the decoder.
        query_stride: query cell size in stride-8 feature cells (also the CIM pooling kernel);
            2 gives one query per 16 x 16 px.
        sim_kernel, cim_kernel: depthwise kernels of SIM (on the query map) and CIM (on the
            feature map).
        ffn_ratio: hidden expansion of the ConvNeXt block and decoder FFNs.
        state_set: ``"4"`` (red, yellow, green, off) or ``"6"`` (DTLD's 6 states).
        box_range_cells: how far a box centre may sit from its query cell centre [query cells].
        box_max_px: largest box side the head can express [px].
        frame_stride: frames between two inputs (1 = consecutive 15 Hz frames).
        nms_iou: post-processing: a detection overlapping a higher-scored one of the same state
            at more than this IoU is dropped (0 = off, the set prediction's raw output). The
            one-to-one training leaves a few duplicates on large, near lights.
        detail: the stride-4 detail path (1 = on): dark2's map, taken to stride 8 by a strided
            conv, is added to the fused stride-8 features, so the 1-3 px heads past 100 m reach
            the head without passing through dark3 and the PAFPN. Its last conv starts at zero:
            a model initialised from one without it computes the same output.
    """

    name: str = "vitlr3"
    size: str = "nano"
    frames: int = 3
    input_w: int = 640
    input_h: int = 384
    depth: float = 0.33
    width: float = 0.25
    depthwise: bool = True
    feat_dim: int = 64
    head_dim: int = 64
    proj_kernel: int = 3
    enc_layers: int = 2
    dec_layers: int = 2
    query_stride: int = 2
    sim_kernel: int = 7
    cim_kernel: int = 7
    ffn_ratio: int = 4
    state_set: Literal["4", "6"] = "4"
    box_range_cells: float = 2.0
    box_max_px: float = 256.0
    frame_stride: int = 1
    nms_iou: float = 0.0
    detail: int = 0

    def __post_init__(self) -> None:
        cell = FEATURE_STRIDE * self.query_stride
        if self.frames < 1 or self.frames > 15:
            raise ConfigError(f"model config: frames={self.frames} is outside 1..15", "use 1, 3, 5 or 7 frames")
        for key in ("input_w", "input_h"):
            value = getattr(self, key)
            if value <= 0 or value % 32 or value % cell:
                raise ConfigError(
                    f"model config: {key}={value} is not a positive multiple of 32 and of the query cell ({cell} px)",
                    f"use a multiple of {math.lcm(32, cell)}, e.g. 640x384",
                )
        if not 0.0 <= self.nms_iou < 1.0:
            raise ConfigError(f"model config: nms_iou={self.nms_iou} is outside [0, 1)",
                              "use 0 (off) or an IoU such as 0.6")
        if self.detail not in (0, 1):
            raise ConfigError(f"model config: detail={self.detail} is not 0 or 1", "use detail=0 (off) or 1 (on)")
        if self.state_set not in STATE_SETS:
            raise ConfigError(f"model config: state_set={self.state_set!r} is unknown", "use '4' or '6'")
        for key in ("proj_kernel", "sim_kernel", "cim_kernel"):
            if getattr(self, key) % 2 != 1:
                raise ConfigError(f"model config: {key}={getattr(self, key)} is even", "use an odd kernel size")
        if min(self.feat_dim, self.head_dim, self.query_stride, self.dec_layers, self.frame_stride) < 1 or self.enc_layers < 0:
            raise ConfigError("model config: feat_dim, head_dim, query_stride and dec_layers must be >= 1",
                              "fix the model config")

    # -- experiments (one per size, YOLOX style) ---------------------------------------------

    @classmethod
    def nano(cls, frames: int = 3, **overrides) -> "VitlrConfig":
        """YOLOX-nano backbone (depth 0.33, width 0.25, depthwise), D = 64; the deployed size."""
        return cls(**{"name": f"vitlr{frames}", "size": "nano", "frames": frames, **overrides})

    @classmethod
    def tiny(cls, frames: int = 3, **overrides) -> "VitlrConfig":
        """YOLOX-tiny backbone (depth 0.33, width 0.375, dense 3x3), D = 96, 3 decoder layers."""
        base = dict(name=f"vitlr{frames}", size="tiny", frames=frames, width=0.375, depthwise=False,
                    feat_dim=96, head_dim=96, dec_layers=3)
        return cls(**{**base, **overrides})

    @classmethod
    def micro(cls, frames: int = 3, **overrides) -> "VitlrConfig":
        """Test-only size: width 0.125, D = 16, 160 x 96 input; trains in seconds, detects little."""
        base = dict(name=f"vitlr{frames}", size="micro", frames=frames, width=0.125, feat_dim=16, head_dim=16,
                    enc_layers=1, dec_layers=1, input_w=160, input_h=96, sim_kernel=3, cim_kernel=5)
        return cls(**{**base, **overrides})

    @classmethod
    def from_size(cls, size: str, frames: int = 3, **overrides) -> "VitlrConfig":
        """The experiment called ``size`` (``nano``, ``tiny`` or ``micro``)."""
        makers = {"nano": cls.nano, "tiny": cls.tiny, "micro": cls.micro}
        if size not in makers:
            raise ConfigError(f"model size {size!r} is unknown", f"use one of {', '.join(makers)}")
        return makers[size](frames=frames, **overrides)

    def replace(self, **changes) -> "VitlrConfig":
        return dataclasses.replace(self, **changes)

    # -- derived -----------------------------------------------------------------------------

    @property
    def states(self) -> tuple[str, ...]:
        """State names in logit order (the no-object logit comes after them)."""
        return STATE_SETS[self.state_set]

    @property
    def num_states(self) -> int:
        """l, the number of states (the head has l + 1 logits)."""
        return len(self.states)

    @property
    def feature_channels(self) -> int:
        """Channels of one frame's backbone output (R and C concatenated): 2 D_f."""
        return 2 * self.feat_dim

    @property
    def feature_size(self) -> tuple[int, int]:
        """(h, w) of the stride-8 map at the configured input size."""
        return self.input_h // FEATURE_STRIDE, self.input_w // FEATURE_STRIDE

    @property
    def query_grid(self) -> tuple[int, int]:
        """(qh, qw) of the query map at the configured input size."""
        h, w = self.feature_size
        return h // self.query_stride, w // self.query_stride

    @property
    def num_queries(self) -> int:
        """m, the number of object queries (boxes per frame)."""
        qh, qw = self.query_grid
        return qh * qw

    @property
    def query_cell_px(self) -> int:
        """Side of one query cell [px]."""
        return FEATURE_STRIDE * self.query_stride


# -- building blocks ---------------------------------------------------------------------------


class BaseConv(nn.Sequential):
    """Conv -> BN -> SiLU (YOLOX ``BaseConv``). Shapes: (B, cin, H, W) -> (B, cout, H/s, W/s)."""

    def __init__(self, cin: int, cout: int, k: int, stride: int = 1, groups: int = 1, act: bool = True) -> None:
        super().__init__(
            nn.Conv2d(cin, cout, k, stride, (k - 1) // 2, groups=groups, bias=False),
            nn.BatchNorm2d(cout, eps=1e-3, momentum=0.03),
            nn.SiLU() if act else nn.Identity(),
        )


class DWConv(nn.Sequential):
    """Depthwise k x k BaseConv then pointwise BaseConv (YOLOX ``DWConv``)."""

    def __init__(self, cin: int, cout: int, k: int, stride: int = 1) -> None:
        super().__init__(BaseConv(cin, cin, k, stride, groups=cin), BaseConv(cin, cout, 1))


def _conv(cin: int, cout: int, k: int, stride: int, depthwise: bool) -> nn.Module:
    return DWConv(cin, cout, k, stride) if depthwise else BaseConv(cin, cout, k, stride)


class Bottleneck(nn.Module):
    def __init__(self, cin: int, cout: int, shortcut: bool, depthwise: bool, expansion: float = 1.0) -> None:
        super().__init__()
        hidden = int(cout * expansion)
        self.conv1 = BaseConv(cin, hidden, 1)
        self.conv2 = _conv(hidden, cout, 3, 1, depthwise)
        self.shortcut = shortcut and cin == cout

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.conv2(self.conv1(x))
        return x + y if self.shortcut else y


class CSPLayer(nn.Module):
    """YOLOX CSP layer: two 1x1 branches, n bottlenecks on one, Concat, 1x1."""

    def __init__(self, cin: int, cout: int, n: int, shortcut: bool, depthwise: bool) -> None:
        super().__init__()
        hidden = int(cout * 0.5)
        self.conv1 = BaseConv(cin, hidden, 1)
        self.conv2 = BaseConv(cin, hidden, 1)
        self.conv3 = BaseConv(2 * hidden, cout, 1)
        self.m = nn.Sequential(*[Bottleneck(hidden, hidden, shortcut, depthwise) for _ in range(n)])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv3(torch.cat([self.m(self.conv1(x)), self.conv2(x)], dim=1))


class SPPBottleneck(nn.Module):
    """Spatial pyramid pooling with MaxPool kernels 5, 9, 13 (stride 1), computed as a cascade.

    Three chained 5x5 max pools give exactly the 5, 9 and 13 pools (max pooling with implicit
    -inf padding composes: 5 then 5 is 9, then 13), as YOLOv5's SPPF does. The cascade matters
    on the NPU: rknn-toolkit2 2.5 rewrites a 13x13 pool that is larger than the 12 x 20 stride-32
    map into pieces that do not reproduce it (cosine 0.97 against onnxruntime in float16, which
    cost the whole backbone 0.82 on some frames); 5x5 pools it runs exactly.
    """

    def __init__(self, cin: int, cout: int, kernels: Sequence[int] = (5, 9, 13)) -> None:
        super().__init__()
        if any(k != 5 + 4 * i for i, k in enumerate(kernels)):
            raise ValueError(f"SPP kernels {tuple(kernels)}: the cascade gives 5, 9, 13, ... only")
        hidden = cin // 2
        self.conv1 = BaseConv(cin, hidden, 1)
        self.n_pools = len(kernels)
        self.pool = nn.MaxPool2d(5, 1, 2)
        self.conv2 = BaseConv(hidden * (len(kernels) + 1), cout, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        outs = [self.conv1(x)]
        for _ in range(self.n_pools):
            outs.append(self.pool(outs[-1]))
        return self.conv2(torch.cat(outs, dim=1))


class CSPDarknet(nn.Module):
    """YOLOX CSPDarknet; returns the stride 8, 16 and 32 maps (dark3, dark4, dark5)."""

    def __init__(self, depth: float, width: float, depthwise: bool) -> None:
        super().__init__()
        c = int(width * 64)
        d = max(round(depth * 3), 1)
        # Focus (strided slicing) is not an NPU op; a 3x3 stride-2 conv sees every pixel too.
        self.stem = BaseConv(3, c, 3, 2)
        self.dark2 = nn.Sequential(_conv(c, 2 * c, 3, 2, depthwise), CSPLayer(2 * c, 2 * c, d, True, depthwise))
        self.dark3 = nn.Sequential(_conv(2 * c, 4 * c, 3, 2, depthwise), CSPLayer(4 * c, 4 * c, 3 * d, True, depthwise))
        self.dark4 = nn.Sequential(_conv(4 * c, 8 * c, 3, 2, depthwise), CSPLayer(8 * c, 8 * c, 3 * d, True, depthwise))
        self.dark5 = nn.Sequential(_conv(8 * c, 16 * c, 3, 2, depthwise), SPPBottleneck(16 * c, 16 * c),
                                   CSPLayer(16 * c, 16 * c, d, False, depthwise))
        self.channels = (4 * c, 8 * c, 16 * c)
        self.c2_channels = 2 * c

    def forward(self, x: torch.Tensor, with_c2: bool = False) -> tuple[torch.Tensor, ...]:
        """The stride 8, 16 and 32 maps (dark3 .. dark5); ``with_c2``: the stride-4 dark2 map first.

        One forward for both, called as the module, so the exported ONNX node names keep their
        ``/darknet/<stage>/`` scopes, which the RKNN float16 spans select by.
        """
        c2 = self.dark2(self.stem(x))
        c3 = self.dark3(c2)
        c4 = self.dark4(c3)
        c5 = self.dark5(c4)
        return (c2, c3, c4, c5) if with_c2 else (c3, c4, c5)


class PAFPN(nn.Module):
    """YOLOX PAFPN (top-down then bottom-up). Returns (P3, P4, P5) at strides 8, 16, 32."""

    def __init__(self, depth: float, channels: tuple[int, int, int], depthwise: bool) -> None:
        super().__init__()
        c3, c4, c5 = channels
        n = round(3 * depth)
        self.up = nn.Upsample(scale_factor=2, mode="nearest")
        self.lateral_conv0 = BaseConv(c5, c4, 1)
        self.C3_p4 = CSPLayer(2 * c4, c4, n, False, depthwise)
        self.reduce_conv1 = BaseConv(c4, c3, 1)
        self.C3_p3 = CSPLayer(2 * c3, c3, n, False, depthwise)
        self.bu_conv2 = _conv(c3, c3, 3, 2, depthwise)
        self.C3_n3 = CSPLayer(2 * c3, c4, n, False, depthwise)
        self.bu_conv1 = _conv(c4, c4, 3, 2, depthwise)
        self.C3_n4 = CSPLayer(2 * c4, c5, n, False, depthwise)

    def forward(self, feats: tuple[torch.Tensor, torch.Tensor, torch.Tensor]):
        x3, x4, x5 = feats
        fpn_out0 = self.lateral_conv0(x5)
        f_out0 = self.C3_p4(torch.cat([self.up(fpn_out0), x4], 1))
        fpn_out1 = self.reduce_conv1(f_out0)
        p3 = self.C3_p3(torch.cat([self.up(fpn_out1), x3], 1))
        p4 = self.C3_n3(torch.cat([self.bu_conv2(p3), fpn_out1], 1))
        p5 = self.C3_n4(torch.cat([self.bu_conv1(p4), fpn_out0], 1))
        return p3, p4, p5


class Backbone(nn.Module):
    """Per-frame feature extractor: CSPDarknet + PAFPN, levels fused at stride 8, R and C branches.

    ``forward(x)``: x (B, 3, H, W) float RGB in [0, 1] -> (B, 2 D_f, H/8, W/8), the regression
    features R in channels [0, D_f) and the classification features C in [D_f, 2 D_f).
    """

    def __init__(self, cfg: VitlrConfig) -> None:
        super().__init__()
        self.darknet = CSPDarknet(cfg.depth, cfg.width, cfg.depthwise)
        self.pafpn = PAFPN(cfg.depth, self.darknet.channels, cfg.depthwise)
        d = cfg.feat_dim
        # YOLOX head stems (1x1 per level), then nearest-upsample-and-add to stride 8: the far
        # (tiny) lights need stride 8, the context (pole, housing, scene) comes from 16 and 32.
        self.stems = nn.ModuleList([BaseConv(c, d, 1) for c in self.darknet.channels])
        self.up2 = nn.Upsample(scale_factor=2, mode="nearest")
        self.up4 = nn.Upsample(scale_factor=4, mode="nearest")
        self.reg = nn.Sequential(_conv(d, d, 3, 1, cfg.depthwise), _conv(d, d, 3, 1, cfg.depthwise))
        self.cls = nn.Sequential(_conv(d, d, 3, 1, cfg.depthwise), _conv(d, d, 3, 1, cfg.depthwise))
        self.detail = None
        if cfg.detail:
            # A 3x3 stride-2 conv keeps each stride-4 phase in its own kernel taps: where in its
            # stride-8 cell a 1-3 px head sits, which the box needs to sub-pixel precision.
            out = nn.Conv2d(d, d, 1)
            nn.init.zeros_(out.weight)
            nn.init.zeros_(out.bias)
            self.detail = nn.Sequential(_conv(self.darknet.c2_channels, d, 3, 2, cfg.depthwise), out)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        levels = self.darknet(x, with_c2=self.detail is not None)
        p3, p4, p5 = self.pafpn(levels[-3:])
        f = self.stems[0](p3) + self.up2(self.stems[1](p4)) + self.up4(self.stems[2](p5))
        if self.detail is not None:
            f = f + self.detail(levels[0])
        return torch.cat([self.reg(f), self.cls(f)], dim=1)


class LayerNorm2d(nn.LayerNorm):
    """LayerNorm over the channels of every position of a (B, C, H, W) map (ConvNeXt's
    channels-first LayerNorm). Exported as Transpose -> LayerNormalization -> Transpose."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x.permute(0, 2, 3, 1)
        x = F.layer_norm(x, self.normalized_shape, self.weight, self.bias, self.eps)
        return x.permute(0, 3, 1, 2)


class ConvProjection(nn.Module):
    """CvT convolutional projection (paper eq. 5): depthwise s x s -> BN -> pointwise.

    (B, n * 2 D_f, h, w) -> (B, D, h, w). The depthwise conv models spatial context within each
    frame's token map; the pointwise conv mixes the frames.
    """

    def __init__(self, cin: int, cout: int, k: int) -> None:
        super().__init__()
        self.dw = nn.Conv2d(cin, cin, k, 1, k // 2, groups=cin, bias=False)
        self.bn = nn.BatchNorm2d(cin)
        self.pw = nn.Conv2d(cin, cout, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.pw(self.bn(self.dw(x)))


class ConvNeXtBlock(nn.Module):
    """x + 1x1(ReLU(1x1(LN(7x7 depthwise(x))))); (B, D, h, w) -> (B, D, h, w)."""

    def __init__(self, dim: int, ratio: int, kernel: int = 7) -> None:
        super().__init__()
        self.dw = nn.Conv2d(dim, dim, kernel, 1, kernel // 2, groups=dim)
        self.norm = LayerNorm2d(dim, eps=1e-6)
        self.pw1 = nn.Conv2d(dim, ratio * dim, 1)
        self.act = nn.ReLU()
        self.pw2 = nn.Conv2d(ratio * dim, dim, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.pw2(self.act(self.pw1(self.norm(self.dw(x)))))


class FFN(nn.Module):
    """Per-position two-layer MLP as 1x1 convs: D -> ratio D -> D, ReLU."""

    def __init__(self, dim: int, ratio: int) -> None:
        super().__init__()
        self.fc1 = nn.Conv2d(dim, ratio * dim, 1)
        self.act = nn.ReLU()
        self.fc2 = nn.Conv2d(ratio * dim, dim, 1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc2(self.act(self.fc1(x)))


class DecoderLayer(nn.Module):
    """One DECO decoder layer: SIM (query-query) then CIM (query-feature).

    ``forward(q, memory)``: q (B, D, qh, qw), memory (B, D, qh * k, qw * k) -> (B, D, qh, qw),
    with k = query stride.
    """

    def __init__(self, dim: int, ratio: int, sim_kernel: int, cim_kernel: int, query_stride: int) -> None:
        super().__init__()
        # SIM: a depthwise conv over the query map is the query-query interaction.
        self.sim_dw = nn.Conv2d(dim, dim, sim_kernel, 1, sim_kernel // 2, groups=dim)
        self.sim_norm1 = LayerNorm2d(dim)
        self.sim_ffn = FFN(dim, ratio)
        self.sim_norm2 = LayerNorm2d(dim)
        # CIM: queries broadcast over their cells, fused with the features, pooled back.
        self.up = nn.Upsample(scale_factor=query_stride, mode="nearest")
        self.cim_dw = nn.Conv2d(dim, dim, cim_kernel, 1, cim_kernel // 2, groups=dim)
        self.cim_norm0 = LayerNorm2d(dim)
        self.pool = nn.MaxPool2d(query_stride, query_stride)  # fixed kernel, static shapes
        self.cim_norm1 = LayerNorm2d(dim)
        self.cim_ffn = FFN(dim, ratio)
        self.cim_norm2 = LayerNorm2d(dim)

    def forward(self, q: torch.Tensor, memory: torch.Tensor) -> torch.Tensor:
        q = self.sim_norm1(q + self.sim_dw(q))
        q = self.sim_norm2(q + self.sim_ffn(q))
        z = self.pool(self.cim_norm0(self.cim_dw(self.up(q) + memory)))
        q = self.cim_norm1(q + z)
        return self.cim_norm2(q + self.cim_ffn(q))


class TemporalHead(nn.Module):
    """Projection + encoder + decoder + heads over the cached features of n frames.

    ``forward(features)``: a list/tuple of n tensors (B, 2 D_f, h, w), oldest first, or one
    stacked tensor (B, n, 2 D_f, h, w) -> ``(boxes (B, m, 4), logits (B, m, l + 1))``, boxes
    normalised (cx, cy, w, h) in [0, 1] of the input size, queries in row-major grid order.
    ``forward_maps`` returns the same as maps (B, 4, qh, qw), (B, l + 1, qh, qw) (export path);
    with ``all_layers=True`` both return a list with one output per decoder layer (for the
    auxiliary losses), the last one being the prediction.
    """

    def __init__(self, cfg: VitlrConfig) -> None:
        super().__init__()
        self.cfg = cfg
        d = cfg.head_dim
        self.proj = ConvProjection(cfg.frames * cfg.feature_channels, d, cfg.proj_kernel)
        self.encoder = nn.Sequential(*[ConvNeXtBlock(d, cfg.ffn_ratio) for _ in range(cfg.enc_layers)])
        self.query_pool = nn.MaxPool2d(cfg.query_stride, cfg.query_stride)
        self.query_in = nn.Conv2d(d, d, 1)
        self.query_embed = nn.Parameter(torch.zeros(1, d, 1, 1))
        # Where a feature cell sits inside its query cell: a learned k x k embedding tiled over the
        # map (periodic, so equivariance with the query-cell period is kept). Max pooling throws
        # position away; this tells a pooled query where inside its cell the light sits.
        self.cell_pos = nn.Parameter(torch.randn(1, d, cfg.query_stride, cfg.query_stride) * 0.1)
        self.decoder = nn.ModuleList([
            DecoderLayer(d, cfg.ffn_ratio, cfg.sim_kernel, cfg.cim_kernel, cfg.query_stride)
            for _ in range(cfg.dec_layers)
        ])
        self.cls_head = nn.Conv2d(d, cfg.num_states + 1, 1)
        self.box_head = nn.Sequential(nn.Conv2d(d, d, 1), nn.ReLU(), nn.Conv2d(d, d, 1), nn.ReLU(), nn.Conv2d(d, 4, 1))
        # Training-only dense head on the encoder map (stride 8): the auxiliary dense loss of
        # tlsim.perception.losses supervises every cell near a light, which trains backbone and
        # encoder for 3 px lights long before the one-to-one decoder has settled. Not exported.
        self.dense_cls = nn.Conv2d(d, cfg.num_states, 1)
        self.dense_box = nn.Sequential(nn.Conv2d(d, d, 1), nn.ReLU(), nn.Conv2d(d, 4, 1))
        a, b, c = self._box_affine(*cfg.query_grid)
        # Not saved in the state_dict: they follow from the config.
        self.register_buffer("box_a", a, persistent=False)
        self.register_buffer("box_b", b, persistent=False)
        self.register_buffer("box_c", c, persistent=False)
        self._init_heads()

    def _init_heads(self) -> None:
        prior = 0.01  # focal-loss prior (Lin et al.): every state starts unlikely, no-object likely
        bias = -math.log((1 - prior) / prior)
        nn.init.constant_(self.cls_head.bias, bias)
        nn.init.constant_(self.dense_cls.bias, bias)
        with torch.no_grad():
            self.cls_head.bias[-1] = -bias
        # Start at the cell centre with a 5 x 13 px box, a typical far vertical head.
        s = self.cfg.box_max_px
        for last in (self.box_head[-1], self.dense_box[-1]):
            nn.init.zeros_(last.weight)
            with torch.no_grad():
                last.bias.copy_(torch.tensor([0.0, 0.0, _logit(math.sqrt(5.0 / s)), _logit(math.sqrt(13.0 / s))]))

    def _stack(self, features) -> torch.Tensor:
        if isinstance(features, torch.Tensor):
            if features.dim() != 5:
                raise ValueError(f"stacked features must be (B, n, C, h, w), got {tuple(features.shape)}")
            b, n, c, h, w = features.shape
            x = features.reshape(b, n * c, h, w)
        else:
            n = len(features)
            x = torch.cat(list(features), dim=1)
        if n != self.cfg.frames:
            raise ValueError(f"the head was built for {self.cfg.frames} frames, got {n}")
        return x

    def _box_affine(self, qh: int, qw: int, cell: float | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Constant maps (1, 4, qh, qw) A, B, C with ``box = s * (s * A + B) + C``, s = sigmoid(raw).

        cx = ref_x + (2 s - 1) range_x and w = max_box * s^2 (normalised), written as one
        elementwise polynomial so the export needs no slicing: only Mul and Add with constants.
        ``cell`` is the grid's cell size [px] (default: the query cell).
        """
        cfg = self.cfg
        cell = float(cfg.query_cell_px if cell is None else cell)
        in_h, in_w = qh * cell, qw * cell
        rx, ry = cfg.box_range_cells * cell / in_w, cfg.box_range_cells * cell / in_h
        ref_x = ((torch.arange(qw, dtype=torch.float32) + 0.5) / qw).view(1, qw).expand(qh, qw)
        ref_y = ((torch.arange(qh, dtype=torch.float32) + 0.5) / qh).view(qh, 1).expand(qh, qw)
        zero = torch.zeros(qh, qw)
        a = torch.stack([zero, zero, zero + cfg.box_max_px / in_w, zero + cfg.box_max_px / in_h]).unsqueeze(0)
        b = torch.stack([zero + 2 * rx, zero + 2 * ry, zero, zero]).unsqueeze(0)
        c = torch.stack([ref_x - rx, ref_y - ry, zero, zero]).unsqueeze(0)
        return a, b, c

    def _decode(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        logits = self.cls_head(q)
        s = torch.sigmoid(self.box_head(q))
        qh, qw = q.shape[-2:]
        if (qh, qw) == tuple(self.box_a.shape[-2:]):
            a, b, c = self.box_a, self.box_b, self.box_c
        else:  # a training crop: same formula, other grid
            a, b, c = (t.to(q.device, q.dtype) for t in self._box_affine(qh, qw))
        return s * (s * a + b) + c, logits

    def _cell_pos_map(self, h, w) -> torch.Tensor:
        """The cell position embedding tiled to (1, D, h, w)."""
        k = self.cfg.query_stride
        reps = (1, 1, int(h) // k, int(w) // k)
        if torch.onnx.is_in_onnx_export():
            # one constant in the graph (a plain Add), instead of Tile/Expand ops
            return torch.from_numpy(np.tile(self.cell_pos.detach().cpu().numpy(), reps))
        return self.cell_pos.repeat(*reps)

    def _memory(self, features) -> torch.Tensor:
        memory = self.encoder(self.proj(self._stack(features)))
        return memory + self._cell_pos_map(*memory.shape[-2:])

    def _decoder(self, memory: torch.Tensor, all_layers: bool):
        q = self.query_in(self.query_pool(memory)) + self.query_embed
        outs = []
        for i, layer in enumerate(self.decoder):
            q = layer(q, memory)
            if all_layers or i == len(self.decoder) - 1:
                outs.append(self._decode(q))
        return outs if all_layers else outs[-1]

    def forward_maps(self, features, all_layers: bool = False):
        return self._decoder(self._memory(features), all_layers)

    def forward(self, features, all_layers: bool = False):
        outs = self.forward_maps(features, all_layers=all_layers)
        if all_layers:
            return [(_flatten(b), _flatten(l)) for b, l in outs]
        return _flatten(outs[0]), _flatten(outs[1])

    def forward_train(self, features) -> dict:
        """Training outputs: ``{"layers": [(boxes (B, m, 4), logits (B, m, l + 1)) per decoder
        layer], "dense": (boxes (B, h * w, 4), logits (B, h * w, l))}``; the dense pair is the
        auxiliary stride-8 head (boxes normalised cxcywh, row-major cells)."""
        memory = self._memory(features)
        layers = [(_flatten(b), _flatten(l)) for b, l in self._decoder(memory, all_layers=True)]
        h, w = memory.shape[-2:]
        a, b, c = (t.to(memory.device, memory.dtype) for t in self._box_affine(h, w, FEATURE_STRIDE))
        s = torch.sigmoid(self.dense_box(memory))
        return {"layers": layers, "dense": (_flatten(s * (s * a + b) + c), _flatten(self.dense_cls(memory)))}


def _flatten(x: torch.Tensor) -> torch.Tensor:
    """(B, C, qh, qw) -> (B, qh * qw, C), row-major over the grid."""
    return x.flatten(2).transpose(1, 2)


def _logit(p: float) -> float:
    return math.log(p / (1.0 - p))


class Vitlr(nn.Module):
    """The whole network: :class:`Backbone` per frame + :class:`TemporalHead`.

    ``forward(frames)``: frames (B, n, 3, H, W) float RGB in [0, 1], oldest first ->
    ``(boxes (B, m, 4), logits (B, m, l + 1))`` for the last frame (see :class:`TemporalHead`).

    ``past_grad=False`` (training only) runs the backbone on the n - 1 past frames without
    gradients: it shares its weights with the current frame's pass, which gets the gradient,
    and it saves most of the backward cost of multi-frame training on a CPU.
    """

    def __init__(self, cfg: VitlrConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.backbone = Backbone(cfg)
        self.temporal_head = TemporalHead(cfg)

    def features(self, frames: torch.Tensor, past_grad: bool = True) -> torch.Tensor:
        """frames (B, n, 3, H, W) -> features (B, n, 2 D_f, H/8, W/8)."""
        b, n, c, h, w = frames.shape
        if past_grad or n == 1 or not torch.is_grad_enabled():
            f = self.backbone(frames.reshape(b * n, c, h, w))
            return f.reshape(b, n, *f.shape[1:])
        with torch.no_grad():
            past = self.backbone(frames[:, :-1].reshape(b * (n - 1), c, h, w))
        cur = self.backbone(frames[:, -1])
        return torch.cat([past.reshape(b, n - 1, *past.shape[1:]), cur.unsqueeze(1)], dim=1)

    def forward(self, frames: torch.Tensor, all_layers: bool = False, past_grad: bool = True):
        return self.temporal_head(self.features(frames, past_grad=past_grad), all_layers=all_layers)

    def forward_train(self, frames: torch.Tensor, past_grad: bool = True) -> dict:
        """Training outputs for frames (B, n, 3, H, W); see :meth:`TemporalHead.forward_train`."""
        return self.temporal_head.forward_train(self.features(frames, past_grad=past_grad))


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def count_flops(model: Vitlr, streaming: bool = False) -> float:
    """Forward FLOPs (2 x multiply-accumulates, as YOLOX reports "GFLOPs") at batch 1.

    ``streaming=True`` counts one backbone pass plus the head (the runtime caches the other n - 1
    frames' features); otherwise n backbone passes plus the head.
    """
    from torch.utils.flop_counter import FlopCounterMode

    cfg = model.cfg
    was_training = model.training
    model.eval()
    try:
        with torch.no_grad():
            x = torch.zeros(1, 3, cfg.input_h, cfg.input_w)
            with FlopCounterMode(display=False) as counter:
                model.backbone(x)
            backbone = counter.get_total_flops()
            feats = [torch.zeros(1, cfg.feature_channels, *cfg.feature_size) for _ in range(cfg.frames)]
            with FlopCounterMode(display=False) as counter:
                model.temporal_head(feats)
            head = counter.get_total_flops()
    finally:
        model.train(was_training)
    return float(backbone * (1 if streaming else cfg.frames) + head)


def frame_mapping(src_frames: int, n: int) -> list[tuple[int, tuple[int, ...], float]]:
    """How :func:`init_from` maps a ``src_frames``-frame temporal projection to n frames.

    One entry per new frame, oldest first: ``(k, group, scale)``. The new frame takes source
    frame k's per-channel tensors (depthwise kernel, BatchNorm) and ``scale`` times the sum of
    the pointwise weight blocks of the source frames in ``group`` (empty: zero weights).

    * n a multiple of ``src_frames`` (I3D-style inflation, ViTLR-1 -> ViTLR-5): tiled, scaled by
      ``src_frames / n``; on n identical frames the new model computes what the source did.
    * n > ``src_frames`` otherwise (extension, ViTLR-3 -> ViTLR-5): the source's frames become the
      newest ones; the older frames copy the source's oldest per-channel tensors with zero
      pointwise weights. The new model computes the source's output on its newest frames, for
      any input.
    * n < ``src_frames`` (reduction, ViTLR-3 -> ViTLR-1): the newest n - 1 frames map one to one;
      the oldest new frame sums the pointwise blocks of the remaining source frames and takes
      the newest of those frames' per-channel tensors. Exact only where those tensors agree, so
      it is a starting point for fine-tuning, not the source's output.
    """
    if src_frames < 1 or n < 1:
        raise ConfigError(f"cannot map {src_frames} frames to {n}", "use models with at least one frame")
    if n % src_frames == 0:
        return [(j % src_frames, (j % src_frames,), src_frames / n) for j in range(n)]
    if n > src_frames:
        extra = n - src_frames
        return [(0, (), 1.0)] * extra + [(j, (j,), 1.0) for j in range(src_frames)]
    folded = src_frames - n  # source frames 0..folded go into the oldest new frame
    return [(folded, tuple(range(folded + 1)), 1.0)] + [(folded + j, (folded + j,), 1.0) for j in range(1, n)]


def init_from(model: Vitlr, state: dict, src_frames: int) -> list[str]:
    """Initialise ``model`` from another ViTLR's ``state`` (e.g. ViTLR-3 -> ViTLR-5); returns the
    names of the tensors it could not take.

    Tensors of equal shape are copied. The temporal projection's input is the frames' feature
    maps stacked oldest first (frame-major); its tensors are mapped from ``src_frames`` to the
    model's n frames by :func:`frame_mapping` (exact for inflation and extension, a starting
    point for reduction), so training starts from the source's accuracy and learns the temporal
    mixing from there.
    """
    n = model.cfg.frames
    plan = frame_mapping(src_frames, n)
    mine = model.state_dict()
    new, skipped = {}, []

    def blocks(value: torch.Tensor, dim: int) -> list[torch.Tensor]:
        return list(value.chunk(src_frames, dim))

    for key, value in state.items():
        if key not in mine:
            skipped.append(key)
            continue
        target = mine[key]
        if value.shape == target.shape:
            new[key] = value
        elif key == "temporal_head.proj.pw.weight" and value.shape[1] * n == target.shape[1] * src_frames:
            src = blocks(value, 1)
            new[key] = torch.cat([sum((src[i] for i in group), torch.zeros_like(src[0])) * scale
                                  for _, group, scale in plan], 1)
        elif key.startswith(("temporal_head.proj.dw.", "temporal_head.proj.bn.")) and value.dim() >= 1 \
                and value.shape[0] * n == target.shape[0] * src_frames:
            src = blocks(value, 0)
            new[key] = torch.cat([src[k] for k, _, _ in plan], 0)
        else:
            skipped.append(key)
    model.load_state_dict({**mine, **new})
    return skipped


def build_model(cfg: VitlrConfig) -> Vitlr:
    """A freshly initialised :class:`Vitlr` for ``cfg``."""
    return Vitlr(cfg)


# -- model folders ---------------------------------------------------------------------------------

WEIGHTS_FILE = "weights.pt"
CONFIG_FILE = "config.json"


def save_model_dir(model: Vitlr, folder, extra: dict | None = None) -> None:
    """Write ``folder/weights.pt`` (state_dict only) and ``folder/config.json``, atomically.

    ``config.json`` holds ``{"model": VitlrConfig fields, **extra}`` (the training policy, the
    training command, validation metrics...).
    """
    import io
    import json
    from pathlib import Path

    from tlsim.config import to_dict
    from tlsim.fsutil import atomic_write_bytes, atomic_write_text

    folder = Path(folder)
    buf = io.BytesIO()
    torch.save({k: v.detach().clone().contiguous() for k, v in model.state_dict().items()}, buf)
    atomic_write_bytes(folder / WEIGHTS_FILE, buf.getvalue())
    atomic_write_text(folder / CONFIG_FILE, json.dumps({"model": to_dict(model.cfg), **(extra or {})}, indent=1) + "\n")


def load_model_dir(folder) -> tuple[Vitlr, dict]:
    """Load a ``models/<name>/`` folder -> (model in eval mode, the whole config.json dict)."""
    import json
    from pathlib import Path

    from tlsim.config import from_dict

    folder = Path(folder)
    cfg_path, w_path = folder / CONFIG_FILE, folder / WEIGHTS_FILE
    if not cfg_path.is_file() or not w_path.is_file():
        raise ConfigError(f"model folder {folder} has no {CONFIG_FILE} and {WEIGHTS_FILE}",
                          "pass --model pointing at a folder written by tlsim.perception.train (e.g. models/vitlr3)")
    try:
        meta = json.loads(cfg_path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise ConfigError(f"{cfg_path}: malformed JSON (line {err.lineno}: {err.msg})", "re-export the model") from None
    if not isinstance(meta, dict) or "model" not in meta:
        raise ConfigError(f"{cfg_path}: no 'model' section", "re-export the model with tlsim.perception.train")
    cfg = from_dict(VitlrConfig, meta["model"], source=str(cfg_path), path="model")
    model = build_model(cfg)
    try:
        state = torch.load(w_path, map_location="cpu", weights_only=True)
    except Exception as err:  # a truncated file, or a pickle that is more than tensors
        raise ConfigError(f"{w_path}: cannot load weights ({type(err).__name__}: {str(err).splitlines()[0][:120]})",
                          "re-export the model; weights.pt must be a state_dict written by tlsim.perception.train") from None
    try:
        model.load_state_dict(state)
    except (RuntimeError, TypeError, AttributeError) as err:
        mine = set(model.state_dict())
        theirs = set(state) if isinstance(state, dict) else set()
        missing, extra = sorted(mine - theirs), sorted(theirs - mine)
        detail = (f"missing {missing[0]!r} and {len(missing) - 1} more" if missing else
                  f"unexpected {extra[0]!r}" if extra else "tensor shapes differ")
        raise ConfigError(f"{w_path}: weights do not fit {cfg_path.name} ({detail})",
                          "weights and config.json must come from the same run (and code version); re-export") from None
    model.eval()
    return model, meta
