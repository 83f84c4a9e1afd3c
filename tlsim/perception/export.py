"""ONNX export of ViTLR (opset 17, static shapes), in the two pieces a runtime runs.

* ``backbone.onnx``: input ``frame`` (1, 3, H, W) float RGB in [0, 1] -> ``features``
  (1, 2 D_f, H/8, W/8). Run once per new frame; keep the last n outputs.
* ``head.onnx``: inputs ``feat_0`` ... ``feat_{n-1}`` (oldest first, each (1, 2 D_f, H/8, W/8)) ->
  ``boxes`` (1, 4, qh, qw) normalised cxcywh and ``logits`` (1, l + 1, qh, qw). Decode them with
  :func:`tlsim.perception.postprocess.maps_to_queries` and :func:`~tlsim.perception.postprocess.decode`.
* ``vitlr.onnx`` (optional): inputs ``frame_0`` ... ``frame_{n-1}`` (1, 3, H, W) -> the same two maps.

The exporter is torch's TorchScript-based one (``dynamo=False``): it needs no onnxscript and
keeps every shape a constant. :data:`ALLOWED_OPS` lists the op types the graphs may contain (the
RKNN-friendly set); :func:`op_types` reads them back for a check.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import torch
from torch import nn

from tlsim.perception.model import Vitlr

OPSET = 17

#: ONNX op types the exported graphs are allowed to hold. BatchNormalization is folded into the
#: convs on export; Transpose appears only around LayerNormalization; Identity only aliases
#: initializers that the exporter de-duplicated (e.g. equal folded biases), a no-op for RKNN.
ALLOWED_OPS = frozenset({
    "Conv", "BatchNormalization", "LayerNormalization", "Relu", "Sigmoid", "Mul", "Add", "Resize", "MaxPool",
    "Concat", "Transpose", "Constant", "Identity",
})


class _Head(nn.Module):
    def __init__(self, model: Vitlr) -> None:
        super().__init__()
        self.head = model.temporal_head

    def forward(self, *feats):
        return self.head.forward_maps(list(feats))


class _Full(nn.Module):
    def __init__(self, model: Vitlr) -> None:
        super().__init__()
        self.model = model

    def forward(self, *frames):
        return self.model.temporal_head.forward_maps([self.model.backbone(f) for f in frames])


def _export(module: nn.Module, args: tuple, path: Path, input_names, output_names) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript exporter is deprecated upstream; it is the static one
        torch.onnx.export(module, args, str(tmp), opset_version=OPSET, dynamo=False, do_constant_folding=True,
                          input_names=list(input_names), output_names=list(output_names))
    os.replace(tmp, path)


def export_onnx(model: Vitlr, folder: str | os.PathLike, full: bool = False) -> dict[str, Path]:
    """Write ``backbone.onnx`` and ``head.onnx`` (and ``vitlr.onnx`` if ``full``) into ``folder``."""
    folder = Path(folder)
    cfg = model.cfg
    frame = torch.zeros(1, 3, cfg.input_h, cfg.input_w)
    feats = tuple(torch.zeros(1, cfg.feature_channels, *cfg.feature_size) for _ in range(cfg.frames))
    out = {"backbone": folder / "backbone.onnx", "head": folder / "head.onnx"}
    was_training = model.training
    # The wrappers must be in eval mode too: the exporter restores each module's mode afterwards,
    # and a wrapper left in training mode would put the model's BatchNorms back into training.
    head, whole = _Head(model).eval(), _Full(model).eval()
    try:
        with torch.no_grad():
            _export(model.eval().backbone, (frame,), out["backbone"], ["frame"], ["features"])
            _export(head, feats, out["head"], [f"feat_{k}" for k in range(cfg.frames)], ["boxes", "logits"])
            if full:
                out["full"] = folder / "vitlr.onnx"
                frames = tuple(torch.zeros(1, 3, cfg.input_h, cfg.input_w) for _ in range(cfg.frames))
                _export(whole, frames, out["full"], [f"frame_{k}" for k in range(cfg.frames)], ["boxes", "logits"])
    finally:
        model.train(was_training)
    return out


def op_types(path: str | os.PathLike) -> set[str]:
    """The set of op types in an ONNX file."""
    import onnx

    return {node.op_type for node in onnx.load(str(path)).graph.node}
