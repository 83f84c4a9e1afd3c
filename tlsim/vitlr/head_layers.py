"""The layers of the ViTLR temporal head: convolutional projection, ConvNeXt encoder block and
DECO decoder layer, with the LayerNorm and FFN they share.

Shapes are (B, C, h, w) maps throughout: every token mixing is a convolution, and every
per-token MLP a pair of 1x1 convs, so the head exports without reshapes (see
:mod:`tlsim.vitlr.model`, "Ops and shapes").
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn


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
