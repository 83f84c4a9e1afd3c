"""The INT8 quantization settings of a ViTLR build (``models/<name>/rknn/quant.json``) and the
layers that custom hybrid quantization keeps in float16.

The settings are chosen by measurement (``python -m tlsim.deploy.export --model M --rknn``) and
read by the RKNN build (:mod:`tlsim.deploy.rknn_build`) and the NPU timing model
(:mod:`tlsim.deploy.npu`), which charges float16 layers more. The float16 spans are found in the
exported ONNX graphs by the node scopes of the backbone stages (``/darknet/<stage>/``) and of
the head's outputs; no rknn-toolkit2 is needed here.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import onnx

from tlsim.errors import TlsimError

QUANT_FILE = "quant.json"
DEFAULT_QUANT = {
    "algorithm": "normal",
    "method": "channel",
    "auto_hybrid": False,
    "fp16_through": "",
    "head_fp16": "",
    "fp16_from": "",
}
#: Backbone stages, input first, that custom hybrid quantization can keep in float16: with
#: ``fp16_through = "dark2"`` every layer from the frame through the end of dark2 runs in float16;
#: with ``fp16_from = "dark2"`` as well, only dark2's layers do (the stem stays INT8).
FP16_STAGES = ("stem", "dark2", "dark3", "dark4")
ALGORITHMS = ("normal", "kl_divergence", "mmse")


class RknnBuildError(TlsimError):
    """rknn-toolkit2 refused to load, build or initialise a model, or its settings are invalid."""


def read_quant(model_dir: str | os.PathLike) -> dict:
    """The model's chosen quantization settings (defaults where no choice was measured)."""
    path = Path(model_dir) / "rknn" / QUANT_FILE
    if not path.is_file():
        return dict(DEFAULT_QUANT)
    data = json.loads(path.read_text(encoding="utf-8"))
    return {**DEFAULT_QUANT, **{k: data[k] for k in DEFAULT_QUANT if k in data}}


def fp16_spans(onnx_path: Path, quant: dict) -> list[list[str]]:
    """The ``[input, output]`` tensor-name pairs that custom hybrid quantization keeps in float16.

    * backbone, ``fp16_through`` (a stage of :data:`FP16_STAGES`, or ''): from the frame (or from
      the start of stage ``fp16_from``) through the end of that stage;
    * head, ``head_fp16`` (``"outputs"`` or ''): the last decoder norm and the box and state
      heads, through the outputs. An INT8 output costs the boxes their precision: normalised
      coordinates in 256 steps are 2.5 px at 640 px, as much as a distant light is wide.

    A graph without the named part (the head has no backbone stages) gives no span for it.
    """
    start, through, head = _fp16_settings(quant)
    return _spans(_graph(onnx_path), through, head, start) if through or head else []


def _fp16_settings(quant: dict) -> tuple[str, str, str]:
    """``(fp16_from, fp16_through, head_fp16)`` of ``quant``, checked."""
    start = quant.get("fp16_from", "")
    through = quant.get("fp16_through", "")
    head = quant.get("head_fp16", "")
    for key, stage in (("fp16_from", start), ("fp16_through", through)):
        if stage and stage not in FP16_STAGES:
            raise RknnBuildError(
                f"{key} {stage!r} is not a backbone stage", f"use one of {', '.join(FP16_STAGES)} or ''"
            )
    if start and (not through or FP16_STAGES.index(start) > FP16_STAGES.index(through)):
        raise RknnBuildError(
            f"fp16_from {start!r} does not come before fp16_through {through!r}",
            "set fp16_through to fp16_from's stage or a later one",
        )
    if head not in ("", "outputs"):
        raise RknnBuildError(f"head_fp16 {head!r} is unknown", "use 'outputs' or ''")
    return start, through, head


def _graph(onnx_path: Path):
    return onnx.load(str(onnx_path), load_external_data=False).graph


def _spans(graph, through: str, head: str, start: str = "") -> list[list[str]]:
    spans = []
    if through:
        last = [n.output[0] for n in graph.node if n.name.startswith(f"/darknet/{through}/")]
        # The stages run in sequence: the first node of stage ``start`` reads the previous stage's output.
        first = (
            next((n.input[0] for n in graph.node if n.name.startswith(f"/darknet/{start}/")), None)
            if start
            else graph.input[0].name
        )
        if last and first is not None:
            spans.append([first, last[-1]])
    if head:
        # From the last decoder layer's output, before its LayerNorm (rknn fuses the norm's
        # transposes away, so their tensors cannot name a span), through both heads.
        producer = {o: n for n in graph.node for o in n.output}
        cls = next((n for n in graph.node if n.name.startswith("/cls_head/")), None)
        if cls is not None:
            t = cls.input[0]
            while t in producer and producer[t].op_type in ("Transpose", "LayerNormalization"):
                t = producer[t].input[0]
            spans += [[t, out.name] for out in graph.output]
    return spans


def fp16_nodes(onnx_path: Path, quant: dict) -> set[str]:
    """Names of the ONNX nodes inside :func:`fp16_spans` (after each span's input, up to its output)."""
    start, through, head = _fp16_settings(quant)
    if not through and not head:
        return set()
    graph = _graph(onnx_path)
    spans = _spans(graph, through, head, start)
    producer = {o: n for n in graph.node for o in n.output}
    inside: set[str] = set()
    for start, end in spans:
        # Ancestors of the end tensor, stopping at the start tensor.
        stack, seen = [end], set()
        while stack:
            t = stack.pop()
            n = producer.get(t)
            if t == start or n is None or n.name in seen:
                continue
            seen.add(n.name)
            stack.extend(n.input)
        inside |= seen
    return inside
