"""YOLOX's CSPDarknet and PAFPN: the multi-scale trunk of the ViTLR backbone.

Also the trunk of the detectors the NPU timing model is calibrated on
(:func:`tlsim.deploy.npu.anchor_graphs`). The stage attribute names (``stem``, ``dark2`` ...
``dark5``) are the ``/darknet/<stage>/`` scopes of the exported ONNX nodes, which the RKNN
float16 spans select by (:mod:`tlsim.deploy.quant`): renaming one changes the deployed build.
"""

from __future__ import annotations

import torch
from torch import nn

from tlsim.vitlr.blocks import BaseConv, CSPLayer, SPPBottleneck, yolox_conv


class CSPDarknet(nn.Module):
    """YOLOX CSPDarknet; returns the stride 8, 16 and 32 maps (dark3, dark4, dark5)."""

    def __init__(self, depth: float, width: float, depthwise: bool) -> None:
        super().__init__()
        c = int(width * 64)
        d = max(round(depth * 3), 1)
        # Focus (strided slicing) is not an NPU op; a 3x3 stride-2 conv sees every pixel too.
        self.stem = BaseConv(3, c, 3, 2)
        self.dark2 = nn.Sequential(yolox_conv(c, 2 * c, 3, 2, depthwise), CSPLayer(2 * c, 2 * c, d, True, depthwise))
        self.dark3 = nn.Sequential(
            yolox_conv(2 * c, 4 * c, 3, 2, depthwise), CSPLayer(4 * c, 4 * c, 3 * d, True, depthwise)
        )
        self.dark4 = nn.Sequential(
            yolox_conv(4 * c, 8 * c, 3, 2, depthwise), CSPLayer(8 * c, 8 * c, 3 * d, True, depthwise)
        )
        self.dark5 = nn.Sequential(
            yolox_conv(8 * c, 16 * c, 3, 2, depthwise),
            SPPBottleneck(16 * c, 16 * c),
            CSPLayer(16 * c, 16 * c, d, False, depthwise),
        )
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
        self.bu_conv2 = yolox_conv(c3, c3, 3, 2, depthwise)
        self.C3_n3 = CSPLayer(2 * c3, c4, n, False, depthwise)
        self.bu_conv1 = yolox_conv(c4, c4, 3, 2, depthwise)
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
