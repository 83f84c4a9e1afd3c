"""The NPU timing model's anchor networks: yolox_s and yolov5n rebuilt from ViTLR's YOLOX blocks.

Rockchip publishes RV1126 frame rates for these two (rknn_model_zoo, INT8, 640 x 640);
:mod:`tlsim.deploy.npu` counts the layers of our rebuilt graphs and fits its rates to those
figures. YOLOX-s is rebuilt exactly (CSPDarknet + PAFPN, depth 0.33, width 0.50, decoupled
head); YOLOv5n as CSPDarknet + PAFPN at depth 0.33, width 0.25 with its coupled 1 x 1 detect
convs (YOLOv5's C3 differs from YOLOX's CSP layer in detail).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import torch
from torch import nn

from tlsim.vitlr.blocks import BaseConv
from tlsim.vitlr.darknet import PAFPN, CSPDarknet


class Detector(nn.Module):
    """CSPDarknet + PAFPN with a YOLOX (``decoupled``) or a YOLOv5 detection head, ``classes`` classes."""

    def __init__(self, depth: float, width: float, decoupled: bool, classes: int = 80) -> None:
        super().__init__()
        self.darknet = CSPDarknet(depth, width, depthwise=False)
        self.pafpn = PAFPN(depth, self.darknet.channels, depthwise=False)
        hid = int(256 * width)
        if decoupled:  # YOLOX head: stem, 2 x 3x3 per branch, cls / reg / obj preds
            self.heads = nn.ModuleList(
                nn.ModuleDict(
                    {
                        "stem": BaseConv(c, hid, 1),
                        "cls": nn.Sequential(BaseConv(hid, hid, 3), BaseConv(hid, hid, 3), nn.Conv2d(hid, classes, 1)),
                        "reg": nn.Sequential(BaseConv(hid, hid, 3), BaseConv(hid, hid, 3), nn.Conv2d(hid, 5, 1)),
                    }
                )
                for c in self.darknet.channels
            )
        else:  # YOLOv5 Detect: one 1x1 conv per level, 3 anchors x (5 + classes)
            self.heads = nn.ModuleList(
                nn.ModuleDict({"pred": nn.Conv2d(c, 3 * (5 + classes), 1)}) for c in self.darknet.channels
            )
        self.decoupled = decoupled

    def forward(self, x):
        outs = []
        for f, h in zip(self.pafpn(self.darknet(x)), self.heads):
            if self.decoupled:
                s = h["stem"](f)
                outs += [h["cls"](s), h["reg"](s)]
            else:
                outs.append(h["pred"](f))
        return tuple(outs)


def anchor_graphs(folder: str | os.PathLike) -> dict[str, Path]:
    """Export the rebuilt anchor networks (yolox_s, yolov5n) at 640 x 640 as ONNX into ``folder``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    nets = {"yolox_s": Detector(0.33, 0.50, True), "yolov5n": Detector(0.33, 0.25, False)}
    paths = {}
    for name, net in nets.items():
        path = folder / f"{name}.onnx"
        with warnings.catch_warnings(), torch.no_grad():
            warnings.simplefilter("ignore")
            torch.onnx.export(
                net.eval(),
                (torch.zeros(1, 3, 640, 640),),
                str(path),
                opset_version=17,
                dynamo=False,
                do_constant_folding=True,
            )
        paths[name] = path
    return paths
