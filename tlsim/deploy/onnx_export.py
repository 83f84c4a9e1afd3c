"""ONNX export of ViTLR (opset 17, static shapes), in the two pieces a runtime runs, and the
cached export of a model folder.

* ``backbone.onnx``: input ``frame`` (1, 3, H, W) float RGB in [0, 1] -> ``features``
  (1, 2 D_f, H/8, W/8). Run once per new frame; keep the last n outputs.
* ``head.onnx``: inputs ``feat_0`` ... ``feat_{n-1}`` (oldest first, each (1, 2 D_f, H/8, W/8)) ->
  ``boxes`` (1, 4, qh, qw) normalised cxcywh and ``logits`` (1, l + 1, qh, qw). Decode them with
  :func:`tlsim.vitlr.postprocess.maps_to_queries` and :func:`~tlsim.vitlr.postprocess.decode`.
* ``vitlr.onnx`` (optional): inputs ``frame_0`` ... ``frame_{n-1}`` (1, 3, H, W) -> the same two maps.

The exporter is torch's TorchScript-based one (``dynamo=False``): it needs no onnxscript and
keeps every shape a constant. :data:`ALLOWED_OPS` lists the op types the graphs may contain (the
RKNN-friendly set); :func:`op_types` reads them back for a check. A model folder keeps its
export in ``onnx/`` (:func:`ensure_onnx`), redone when the weights or :data:`EXPORT_VERSION` change.
"""

from __future__ import annotations

import hashlib
import json
import os
import secrets
import warnings
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
import torch
from torch import nn

from tlsim.deploy.ort_options import session_options
from tlsim.fsutil import atomic_write_text
from tlsim.vitlr.model import WEIGHTS_FILE, Vitlr

OPSET = 17

#: ONNX op types the exported graphs are allowed to hold. BatchNormalization is folded into the
#: convs on export; Transpose appears only around LayerNormalization; Identity only aliases
#: initializers that the exporter de-duplicated (e.g. equal folded biases), a no-op for RKNN.
ALLOWED_OPS = frozenset(
    {
        "Conv",
        "BatchNormalization",
        "LayerNormalization",
        "Relu",
        "Sigmoid",
        "Mul",
        "Add",
        "Resize",
        "MaxPool",
        "Concat",
        "Transpose",
        "Constant",
        "Identity",
    }
)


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


#: Bumped when the exported graph changes for the same weights (cached ONNX files are redone).
#: 2: the SPP pools as a cascade of 5x5 max pools (see :class:`~tlsim.vitlr.blocks.SPPBottleneck`).
EXPORT_VERSION = 2


def _export(module: nn.Module, args: tuple, path: Path, input_names, output_names) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    # A temp name of this process's own: two test workers may export the same model at once, and
    # with one shared name each would write into the other's half-written file.
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        _export_to(module, args, tmp, input_names, output_names)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _export_to(module: nn.Module, args: tuple, tmp: Path, input_names, output_names) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript exporter is deprecated upstream; it is the static one
        torch.onnx.export(
            module,
            args,
            str(tmp),
            opset_version=OPSET,
            dynamo=False,
            do_constant_folding=True,
            input_names=list(input_names),
            output_names=list(output_names),
        )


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
    return {node.op_type for node in onnx.load(str(path)).graph.node}


# -- the check and the cache ----------------------------------------------------------------------


def check_onnx(model: Vitlr, folder: str | os.PathLike, seed: int = 0) -> dict:
    """ONNX checker on both files, and onnxruntime against torch on random inputs.

    Returns ``{"backbone_max_abs_diff", "head_max_abs_diff", "ops"}``.
    """
    folder = Path(folder)
    cfg = model.cfg
    g = torch.Generator().manual_seed(seed)
    frame = torch.rand(1, 3, cfg.input_h, cfg.input_w, generator=g)
    out = {"ops": {}}
    model = model.eval()
    with torch.no_grad():
        feat = model.backbone(frame)
        feats = [feat] + [
            model.backbone(torch.rand(1, 3, cfg.input_h, cfg.input_w, generator=g)) for _ in range(cfg.frames - 1)
        ]
        ref = model.temporal_head.forward_maps(feats)
    for name in ("backbone", "head"):
        path = folder / f"{name}.onnx"
        onnx.checker.check_model(onnx.load(str(path)))
        out["ops"][name] = sorted(op_types(path))
        sess = ort.InferenceSession(str(path), session_options(), providers=["CPUExecutionProvider"])
        if name == "backbone":
            got = sess.run(None, {"frame": frame.numpy()})
            out["backbone_max_abs_diff"] = float(np.abs(got[0] - feat.numpy()).max())
        else:
            got = sess.run(None, {f"feat_{k}": f.numpy() for k, f in enumerate(feats)})
            out["head_max_abs_diff"] = float(max(np.abs(a - b.numpy()).max() for a, b in zip(got, ref)))
    return out


def onnx_dir(model_dir: str | os.PathLike) -> Path:
    """Where a model folder keeps its ONNX files."""
    return Path(model_dir) / "onnx"


def export_source(model_dir: str | os.PathLike) -> dict:
    """What an export is made from: ``{"weights_sha256", "export_version"}`` (see :func:`ensure_onnx`)."""
    weights = Path(model_dir) / WEIGHTS_FILE
    digest = hashlib.sha256(weights.read_bytes()).hexdigest() if weights.is_file() else ""
    return {"weights_sha256": digest, "export_version": EXPORT_VERSION}


def graph_digest(path: str | os.PathLike) -> str:
    """SHA-256 of an ONNX file's graph without its float values: the same on every machine.

    The exported bytes are not: constant folding (BatchNorm into Conv, for one) runs on the host's
    math kernels, and the folded weights differ in their last bits between CPUs (an AVX-512 and an
    AVX2 export of ViTLR-3 differ). The digest covers each node's op, name, inputs, outputs and
    attributes (a tensor attribute by its type and shape), the initializers' names, types and
    shapes, and the graph's inputs and outputs: what decides which tensor a quantization
    parameter belongs to. The values are vouched for by :func:`export_source` instead.
    """
    graph = onnx.load(str(path)).graph
    h = hashlib.sha256()

    def put(*parts) -> None:
        h.update(json.dumps(parts).encode())

    for node in graph.node:
        attrs = []
        for a in node.attribute:
            if a.type == onnx.AttributeProto.TENSOR:
                attrs.append((a.name, "tensor", a.t.data_type, list(a.t.dims)))
            else:
                attrs.append((a.name, str(onnx.helper.get_attribute_value(a))))
        put("node", node.op_type, node.name, list(node.input), list(node.output), attrs)
    for init in graph.initializer:
        put("init", init.name, init.data_type, list(init.dims))
    for kind, values in (("input", graph.input), ("output", graph.output)):
        for v in values:
            put(kind, v.name, str(v.type))
    return h.hexdigest()


def ensure_onnx(model, model_dir: str | os.PathLike) -> Path:
    """``models/<name>/onnx/{backbone,head}.onnx``, exported now if missing or made from other weights.

    ``onnx/source.json`` records the SHA-256 of the ``weights.pt`` the files came from (file
    times are no guide: a git checkout gives every file the same age) and the exporter's
    :data:`EXPORT_VERSION` (the graph can change with the same weights).
    """
    folder = onnx_dir(model_dir)
    source = folder / "source.json"
    want = export_source(model_dir)
    try:
        recorded = json.loads(source.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        recorded = None
    files = [folder / "backbone.onnx", folder / "head.onnx"]
    if recorded != want or not all(f.is_file() for f in files):
        export_onnx(model, folder)
        atomic_write_text(source, json.dumps(want) + "\n")
    return folder
