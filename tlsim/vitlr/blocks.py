"""YOLOX building blocks (Ge et al. 2021) as ViTLR uses them: conv-BN-SiLU, depthwise-separable
conv, the CSP bottleneck layer and spatial pyramid pooling.

Shapes are (B, C, H, W); ``s`` is a conv's stride. Only ops that rknn-toolkit2 runs on the NPU
(Conv, BatchNorm folded into it, SiLU as Sigmoid * Mul, MaxPool, Concat, Add).
"""

from __future__ import annotations

from typing import Sequence

import torch
from torch import nn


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


def yolox_conv(cin: int, cout: int, k: int, stride: int, depthwise: bool) -> nn.Module:
    """A k x k :class:`DWConv` if ``depthwise`` (YOLOX-nano), else a dense :class:`BaseConv`."""
    return DWConv(cin, cout, k, stride) if depthwise else BaseConv(cin, cout, k, stride)


class Bottleneck(nn.Module):
    def __init__(self, cin: int, cout: int, shortcut: bool, depthwise: bool, expansion: float = 1.0) -> None:
        super().__init__()
        hidden = int(cout * expansion)
        self.conv1 = BaseConv(cin, hidden, 1)
        self.conv2 = yolox_conv(hidden, cout, 3, 1, depthwise)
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
