"""The ``int8`` backend: the INT8 graph of the RKNN build, emulated in onnxruntime (CPU) as a QDQ model.

The ``rknn`` backend runs the INT8 model in rknn-toolkit2's x86 simulator: about a minute to
build at start-up and about 160 ms per frame. This backend runs the same quantization in
onnxruntime, without rknn-toolkit2, in well under a second of start-up and at 1.5-2x the float
ONNX model's time per frame: it reads the float ONNX export and
``models/<name>/rknn/int8_params.json`` (rknn's own choices, extracted once by
``python -m tlsim.deploy.export --model M --int8``; :mod:`tlsim.deploy.int8_params`) and builds
per half a QDQ ONNX model:

* **activations**: a QuantizeLinear / DequantizeLinear pair (int8, rknn's per-tensor scale and
  zero point; both round half to even) on every tensor rknn quantizes: the frame (the model
  input), every conv / SiLU / add / concat / pool / resize / LayerNorm output and the outputs.
  The conv outputs rknn fuses with the activation or residual add after them (``qmode:
  replace``) get none: the fused op computes them in float, as the emulation does. SiLU
  (Sigmoid * Mul, rknn's ``exSwish``) and LayerNorm (with its transposes, ``exNorm``) are
  quantized at their output only, as in rknn. A max pool, nearest resize or concat whose INT8
  inputs share its output's grid gets no pair (it would be a no-op).
* **weights**: every INT8 conv's weights fake-quantized per output channel, asymmetric int8 with
  rknn's scale and zero point, and its bias rounded to rknn's int32 grid (input scale times
  weight scale); a depthwise conv whose residual add rknn folds into its kernel is folded first,
  and a constant add rknn folds into a conv's bias likewise, so the folded kernel and bias are
  the ones quantized. The LayerNorm scales and biases are int8 per tensor, as in rknn. Weights
  stay float32 arrays on the int8 grid: int8 weights behind a DequantizeLinear would let
  onnxruntime fuse integer kernels, which take no per-channel weight zero points.
* **float16 spans** (``quant.json``'s ``fp16_through`` / ``head_fp16``,
  :func:`~tlsim.deploy.quant.fp16_nodes`): no QDQ inside them, as on the NPU; their weights are
  rounded to float16 and every tensor rknn keeps in float16 (each layer's output, a fused conv's
  too: the simulator's dumps hold them on the float16 grid) is rounded to float16 (Cast, Cast
  back), the arithmetic in between being float32. A span's output feeding an INT8 layer is
  quantized on that edge, and an INT8 tensor feeding a span is dequantized.

**Fidelity.** Fed the simulator's own inputs (its per-layer dumps from ``accuracy_analysis``),
each quantized layer of the emulation gives the simulator's int8 value for at least 99.99 % of
the elements; the rest sit within 1e-6 of a rounding boundary. Chained through the network such
one-step differences spread: on ViTLR-3 about 60 % of the backbone's output values are
bit-identical to the simulator's and 95 % within one step, about as far apart as two float
orderings of the emulation itself (onnxruntime with and without its graph optimizations, or
float32 against float64). The detection-level agreement is in the deploy README.

The QDQ models are cached under ``~/.cache/tlsim/int8/<model>-<key>/`` (``TLSIM_CACHE`` moves
it), keyed by the ONNX files, the parameters and :data:`BUILD_VERSION`. Missing or stale
parameters raise :class:`~tlsim.deploy.int8_params.Int8ParamsError` naming the command.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import onnx
import onnxruntime as ort
from onnx import TensorProto, helper, numpy_helper

from tlsim.deploy.int8_params import HALVES, fold_residual_kernel, read_params, weight_qparams
from tlsim.deploy.onnx_export import ensure_onnx
from tlsim.deploy.ort_options import session_options
from tlsim.deploy.quant import fp16_nodes

#: Bumped when the QDQ graph built from the same parameters changes (invalidates the cache).
BUILD_VERSION = 7
#: onnxruntime graph rewrites that would change the emulated arithmetic: ``WeightBiasQuantization``
#: re-quantizes the float weights of a conv between DequantizeLinear and QuantizeLinear with its own
#: (symmetric) parameters. ``session.disable_quant_qdq`` also turns off the other QDQ rewrites (the
#: fusions into integer kernels, which take no per-channel weight zero points, and the per-consumer
#: copies of each DequantizeLinear): the same output, about 8 % faster here.
DISABLED_OPTIMIZERS = ("WeightBiasQuantization",)
SESSION_CONFIG = {"session.disable_quant_qdq": "1"}


def cache_root() -> Path:
    return (Path(os.environ.get("TLSIM_CACHE", Path.home() / ".cache" / "tlsim")) / "int8").resolve()


def fake_quantize(w: np.ndarray, scale: np.ndarray, zero_point: np.ndarray) -> np.ndarray:
    """Per-output-channel int8 round trip: ``(clip(round(w / s) + z, -128, 127) - z) * s``."""
    shape = (-1,) + (1,) * (w.ndim - 1)
    s, z = np.asarray(scale, np.float64).reshape(shape), np.asarray(zero_point, np.float64).reshape(shape)
    q = np.clip(np.round(w.astype(np.float64) / s) + z, -128, 127)
    return ((q - z) * s).astype(np.float32)


#: Ops whose output of INT8 inputs lies on their input grid (a QDQ there with the same scale is a no-op).
_GRID_OPS = ("MaxPool", "Resize", "Concat")


def _attr(node, name: str, default=None):
    for a in node.attribute:
        if a.name == name:
            return helper.get_attribute_value(a)
    return default


def _passthrough(node) -> bool:
    """A node that passes its one input through unchanged."""
    return node.op_type == "Identity" or (node.op_type == "Concat" and len(node.input) == 1)


class _Builder:
    """Edits one half's float graph into its QDQ emulation."""

    def __init__(self, model: onnx.ModelProto, half: dict, fp16: set[str]) -> None:
        self.model, self.half, self.fp16 = model, half, fp16
        self.g = model.graph
        self.inits = {t.name: t for t in self.g.initializer}
        self.after: dict[str, list] = {}  # tensor -> nodes to insert after its producer (or at the start)
        self.qdq = 0
        self.skipped = 0  # QDQ pairs left out as exact no-ops

    def set_init(self, name: str, arr: np.ndarray) -> None:
        self.inits[name].CopyFrom(numpy_helper.from_array(arr, name))

    def folds(self) -> None:
        """rknn's fusions of an Add into the conv before it: the residual into the kernel, a constant into the bias."""
        nodes = {n.name: n for n in self.g.node}
        for kind, conv_name, add_name in self.half.get("folds", []):
            conv, add = nodes[conv_name], nodes[add_name]
            if kind == "residual":
                self.set_init(conv.input[1], fold_residual_kernel(numpy_helper.to_array(self.inits[conv.input[1]])))
            else:
                (other,) = [i for i in add.input if i != conv.output[0]]
                c = numpy_helper.to_array(self.inits[other])
                b = numpy_helper.to_array(self.inits[conv.input[2]])
                self.set_init(conv.input[2], (b + c.reshape(-1)).astype(np.float32))
            conv.output[0] = add.output[0]
            self.g.node.remove(add)

    def weights(self) -> None:
        overrides = self.half.get("weight_overrides", {})
        acts = self.half["activations"]
        convs = {n.input[1]: n for n in self.g.node if n.op_type == "Conv"}
        producer = {o: n for n in self.g.node for o in n.output}
        for name in self.half.get("weights", []):
            w = numpy_helper.to_array(self.inits[name])
            scale, zp = (np.asarray(v) for v in overrides[name]) if name in overrides else weight_qparams(w)
            self.set_init(name, fake_quantize(w, scale, zp))
            conv, src = convs[name], convs[name].input[0]
            while src not in acts and src in producer and _passthrough(producer[src]):
                src = producer[src].input[0]  # a one-input Concat (ViTLR-1's head): rknn drops it
            if len(conv.input) > 2 and src in acts:  # int32 bias at input scale x weight scale
                step = acts[src][0] * np.asarray(scale, np.float64)
                b = numpy_helper.to_array(self.inits[conv.input[2]]).astype(np.float64)
                self.set_init(conv.input[2], (np.round(b / step) * step).astype(np.float32))
        int8_readers = {i for n in self.g.node if n.name not in self.fp16 for i in n.input}
        for name, (scale, zp) in self.half.get("constants", {}).items():  # LayerNorm scale / bias
            if name in int8_readers:
                w = numpy_helper.to_array(self.inits[name])
                self.set_init(name, fake_quantize(w.reshape(1, -1), [scale], [zp]).reshape(w.shape))
        for n in self.g.node:  # float16 layers: weights and biases in float16
            if n.name in self.fp16 and n.op_type in ("Conv", "LayerNormalization"):
                for name in n.input[1:]:
                    if name in self.inits:
                        w = numpy_helper.to_array(self.inits[name])
                        self.set_init(name, w.astype(np.float16).astype(np.float32))

    def half_precision(self) -> None:
        """Round every float16 tensor of rknn's (a float16 layer's output) to float16: Cast, Cast back."""
        inputs = {i.name for i in self.g.input}
        # Unlike an INT8 conv's, a float16 conv's output is rounded before the activation fused after it.
        for name in self.half.get("float16", []):
            src = f"{name}/float32"
            if name in inputs:
                for n in self.g.node:
                    n.input[:] = [src if i == name else i for i in n.input]
                src, name = name, src
            else:
                for n in self.g.node:
                    n.output[:] = [src if o == name else o for o in n.output]
            self.after.setdefault(src, []).extend(
                [
                    helper.make_node("Cast", [src], [f"{name}/float16"], to=TensorProto.FLOAT16),
                    helper.make_node("Cast", [f"{name}/float16"], [name], to=TensorProto.FLOAT),
                ]
            )

    def _on_grid(self, node, params: list) -> bool:
        """Whether ``node`` (max pool, nearest resize, concat) reads only INT8 tensors on the grid ``params``:
        its output is then on that grid already and a QDQ pair there would be a no-op."""
        if node is None or node.op_type not in _GRID_OPS or node.name in self.fp16:
            return False
        if node.op_type == "Resize" and _attr(node, "mode", b"nearest") != b"nearest":
            return False
        data = node.input if node.op_type == "Concat" else node.input[:1]
        return all(self.half["activations"].get(i) == params for i in data)

    def activations(self) -> None:
        float16 = set(self.half.get("float16", []))
        consumers: dict[str, list] = {}
        for n in self.g.node:
            for i in n.input:
                consumers.setdefault(i, []).append(n)
        outputs = {o.name for o in self.g.output}
        producer = {o: n for n in self.g.node for o in n.output}
        acts = self.half["activations"]
        on_grid = {name for name, params in acts.items() if self._on_grid(producer.get(name), params)}
        for name, (scale, zp) in acts.items():
            # An INT8 tensor is read as INT8 by every layer; a float16 one only by the INT8 layers after it.
            readers = [n for n in consumers.get(name, []) if name not in float16 or n.name not in self.fp16]
            as_output = name in outputs and name not in float16
            if not readers and not as_output:
                continue
            if name in on_grid:
                self.skipped += 1
                continue
            src = name
            if as_output:  # the producer writes <name>/float; the DequantizeLinear writes the output
                src = f"{name}/float"
                for n in self.g.node:
                    n.output[:] = [src if o == name else o for o in n.output]
            s, z = f"{name}/scale", f"{name}/zero_point"
            self.g.initializer.extend(
                [
                    numpy_helper.from_array(np.array(scale, np.float32), s),
                    numpy_helper.from_array(np.array(zp, np.int8), z),
                ]
            )
            dq = name if as_output else f"{name}/dq"
            self.after.setdefault(src, []).extend(
                [
                    helper.make_node("QuantizeLinear", [src, s, z], [f"{name}/q"], name=f"{name}/QuantizeLinear"),
                    helper.make_node("DequantizeLinear", [f"{name}/q", s, z], [dq], name=f"{name}/DequantizeLinear"),
                ]
            )
            for n in readers:
                n.input[:] = [dq if i == name else i for i in n.input]
            self.qdq += 1

    def finish(self) -> onnx.ModelProto:
        """Insert the QDQ pairs right after their producers (the graph stays topologically sorted)."""
        nodes: list = []

        def emit(tensor: str) -> None:
            for q in self.after.pop(tensor, []):
                nodes.append(q)
                for o in q.output:
                    emit(o)

        for i in self.g.input:
            emit(i.name)
        for n in list(self.g.node):
            nodes.append(n)
            for o in n.output:
                emit(o)
        del self.g.node[:]
        self.g.node.extend(nodes)
        used = {i for n in nodes for i in n.input}
        unused = [t for t in self.g.initializer if t.name not in used]  # e.g. a constant folded into a bias
        for t in unused:
            self.g.initializer.remove(t)
        return self.model


def qdq_model(onnx_path: Path, half: dict, quant: dict) -> onnx.ModelProto:
    """The QDQ emulation of one half (``onnx_path``) from its parameters (:func:`read_params`'s ``[half]``)."""
    b = _Builder(onnx.load(str(onnx_path)), half, fp16_nodes(onnx_path, quant))
    b.folds()
    b.weights()
    b.half_precision()
    b.activations()
    model = b.finish()
    onnx.checker.check_model(model)
    return model


def ensure_qdq(onnx_dir: Path, params: dict) -> Path:
    """The cached folder holding ``backbone.onnx`` and ``head.onnx``, the QDQ models (built now if missing)."""
    h = hashlib.sha256(f"{BUILD_VERSION}".encode())
    for half in HALVES:
        h.update((Path(onnx_dir) / f"{half}.onnx").read_bytes())
    h.update(json.dumps({k: params[k] for k in (*HALVES, "quant")}, sort_keys=True).encode())
    folder = cache_root() / f"{params.get('model', 'vitlr')}-{h.hexdigest()[:16]}"
    if all((folder / f"{half}.onnx").is_file() for half in HALVES):
        return folder
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=".qdq-", dir=folder.parent))
    try:
        for half in HALVES:
            onnx.save(
                qdq_model(Path(onnx_dir) / f"{half}.onnx", params[half], params["quant"]), str(tmp / f"{half}.onnx")
            )
        os.replace(tmp, folder)
    except OSError:  # another process finished the same cache first
        if not all((folder / f"{half}.onnx").is_file() for half in HALVES):
            raise
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return folder


class Int8Backend:
    """onnxruntime (CPU) on the QDQ emulation of the RKNN INT8 build: the ``int8`` backend."""

    name = "int8"

    def __init__(self, qdq_dir: str | os.PathLike, threads: int | None = None, params: dict | None = None) -> None:
        qdq_dir = Path(qdq_dir)
        opts = session_options(threads, SESSION_CONFIG)
        self.params = params or {}
        kw = {"providers": ["CPUExecutionProvider"], "disabled_optimizers": list(DISABLED_OPTIMIZERS)}
        self._bb = ort.InferenceSession(str(qdq_dir / "backbone.onnx"), opts, **kw)
        self._hd = ort.InferenceSession(str(qdq_dir / "head.onnx"), opts, **kw)
        self._head_inputs = [i.name for i in self._hd.get_inputs()]

    @classmethod
    def build(
        cls, model, model_dir: str | os.PathLike, threads: int | None = None, progress=None, quant: dict | None = None
    ) -> "Int8Backend":
        """The model folder's backend: its ONNX export, checked parameters and (cached) QDQ models."""
        onnx_dir = ensure_onnx(model, model_dir)
        params = read_params(model_dir, onnx_dir, quant)
        folder = ensure_qdq(onnx_dir, params)
        if progress:
            progress(f"int8 {model.cfg.name}: QDQ emulation of the rknn INT8 build ({folder})")
        return cls(folder, threads, params)

    def backbone(self, x: np.ndarray) -> np.ndarray:
        return self._bb.run(None, {"frame": np.ascontiguousarray(x, dtype=np.float32)})[0]

    def head(self, feats) -> tuple[np.ndarray, np.ndarray]:
        boxes, logits = self._hd.run(None, dict(zip(self._head_inputs, feats)))
        return boxes, logits
