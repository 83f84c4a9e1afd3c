"""ViTLR's architecture settings: :class:`VitlrConfig`, the state sets and the feature stride.

No torch here: the data readers, the metrics and the deployed runtimes read a model's
configuration without building the network (:mod:`tlsim.vitlr.model` builds it).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal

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
            raise ConfigError(
                f"model config: nms_iou={self.nms_iou} is outside [0, 1)", "use 0 (off) or an IoU such as 0.6"
            )
        if self.detail not in (0, 1):
            raise ConfigError(f"model config: detail={self.detail} is not 0 or 1", "use detail=0 (off) or 1 (on)")
        if self.state_set not in STATE_SETS:
            raise ConfigError(f"model config: state_set={self.state_set!r} is unknown", "use '4' or '6'")
        for key in ("proj_kernel", "sim_kernel", "cim_kernel"):
            if getattr(self, key) % 2 != 1:
                raise ConfigError(f"model config: {key}={getattr(self, key)} is even", "use an odd kernel size")
        if (
            min(self.feat_dim, self.head_dim, self.query_stride, self.dec_layers, self.frame_stride) < 1
            or self.enc_layers < 0
        ):
            raise ConfigError(
                "model config: feat_dim, head_dim, query_stride and dec_layers must be >= 1", "fix the model config"
            )

    # -- experiments (one per size, YOLOX style) ---------------------------------------------

    @classmethod
    def nano(cls, frames: int = 3, **overrides) -> "VitlrConfig":
        """YOLOX-nano backbone (depth 0.33, width 0.25, depthwise), D = 64; the deployed size."""
        return cls(**{"name": f"vitlr{frames}", "size": "nano", "frames": frames, **overrides})

    @classmethod
    def tiny(cls, frames: int = 3, **overrides) -> "VitlrConfig":
        """YOLOX-tiny backbone (depth 0.33, width 0.375, dense 3x3), D = 96, 3 decoder layers."""
        base = dict(
            name=f"vitlr{frames}",
            size="tiny",
            frames=frames,
            width=0.375,
            depthwise=False,
            feat_dim=96,
            head_dim=96,
            dec_layers=3,
        )
        return cls(**{**base, **overrides})

    @classmethod
    def micro(cls, frames: int = 3, **overrides) -> "VitlrConfig":
        """Test-only size: width 0.125, D = 16, 160 x 96 input; trains in seconds, detects little."""
        base = dict(
            name=f"vitlr{frames}",
            size="micro",
            frames=frames,
            width=0.125,
            feat_dim=16,
            head_dim=16,
            enc_layers=1,
            dec_layers=1,
            input_w=160,
            input_h=96,
            sim_kernel=3,
            cim_kernel=5,
        )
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
