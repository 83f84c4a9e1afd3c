"""The ViTLR backbone: one frame in, its stride-8 features ``F = {R, C}`` out (paper eq. 4).

YOLOX CSPDarknet + PAFPN (:mod:`tlsim.vitlr.darknet`), the three levels fused at stride 8, then
YOLOX-style regression and classification branches. A runtime runs it once per new frame and
caches the output for the next n - 1 frames (:class:`tlsim.deploy.runtime.StreamingVitlr`).
"""

from __future__ import annotations

import torch
from torch import nn

from tlsim.vitlr.blocks import BaseConv, yolox_conv
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.darknet import PAFPN, CSPDarknet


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
        self.reg = nn.Sequential(yolox_conv(d, d, 3, 1, cfg.depthwise), yolox_conv(d, d, 3, 1, cfg.depthwise))
        self.cls = nn.Sequential(yolox_conv(d, d, 3, 1, cfg.depthwise), yolox_conv(d, d, 3, 1, cfg.depthwise))
        self.detail = None
        if cfg.detail:
            # A 3x3 stride-2 conv keeps each stride-4 phase in its own kernel taps: where in its
            # stride-8 cell a 1-3 px head sits, which the box needs to sub-pixel precision.
            out = nn.Conv2d(d, d, 1)
            nn.init.zeros_(out.weight)
            nn.init.zeros_(out.bias)
            self.detail = nn.Sequential(yolox_conv(self.darknet.c2_channels, d, 3, 2, cfg.depthwise), out)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        levels = self.darknet(x, with_c2=self.detail is not None)
        p3, p4, p5 = self.pafpn(levels[-3:])
        f = self.stems[0](p3) + self.up2(self.stems[1](p4)) + self.up4(self.stems[2](p5))
        if self.detail is not None:
            f = f + self.detail(levels[0])
        return torch.cat([self.reg(f), self.cls(f)], dim=1)
