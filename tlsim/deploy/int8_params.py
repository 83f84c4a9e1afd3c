"""rknn-toolkit2's INT8 quantization of a ViTLR build, mapped onto the float ONNX graphs, as the
parameters of its onnxruntime emulation (``models/<name>/rknn/int8_params.json``; the emulation is
:mod:`tlsim.deploy.int8`).

    python -m tlsim.deploy.export --model models/vitlr3 --int8      # needs rknn-toolkit2

**Extraction.** Each half (backbone, head) is loaded into rknn-toolkit2 with the build's settings
(``rknn/quant.json``: algorithm, per-channel weights, the float16 spans of :func:`fp16_spans`) and
quantized on the build's calibration set (:func:`~tlsim.deploy.rknn_build.calibration_tensors`:
the 100 frames of ``models/calib``; the head on the float backbone's features of every n-frame
window) by ``hybrid_quantization_step1``, which is what a custom hybrid build runs before step 2
(a build without float16 spans runs it with ``custom_hybrid=None``, on the same quantizer and
data as ``build``). Step 1 writes three files; we read:

* ``<stem>.quantization.cfg`` (YAML): the per-tensor INT8 scale and zero point (asymmetric, int8)
  of every activation rknn quantizes, named as in rknn's fused graph, and
  ``custom_quantize_layers``, the tensors the float16 spans keep in float16;
* ``<stem>.data`` (a pickle; its ``quant_tab``): the same activations plus the weights (int8,
  asymmetric, per output channel: ``scale = (max(w_max, 0) - min(w_min, 0)) / 255``,
  ``zero_point = round(-128 - min(w_min, 0) / scale)``), the int32 biases, and ``qmode: replace``
  on the conv outputs that rknn fuses with the activation or residual add after them: those are
  computed inside the fused op and never quantized (the simulator's layer dumps hold them off the
  INT8 grid, the fused op's output on it). The cfg does not hold the weights or these flags;
* ``<stem>.model`` (rknn's fused graph, an ONNX protobuf with rknn's own ops): which weight each
  conv reads.

**Mapping to ONNX names.** A tensor rknn keeps the name of maps to itself; ``X_int8`` of a graph
input or output ``X`` is the quantization of the frame (the model input) or of an output;
``<node>#1`` (rknn's ``exNorm``, which fuses Transpose - LayerNormalization - Transpose) is the
output of the Transpose after that LayerNormalization node; a depthwise conv whose weight rknn
renames ``<weight>_new`` is the conv with its residual add folded in (kernel + 1 at the centre,
output = the Add's output), and a conv whose output rknn names after the Add of a constant that
follows it has the constant folded into its bias: the emulation folds the same way, so the folded
kernel and bias are quantized as on the NPU. Each half's ``mapping`` record counts the cfg tensors, the matched ones, the fused
(unquantized) ones and lists any unmatched name.

The JSON records what the ONNX files were made from (the SHA-256 of ``weights.pt`` and the
exporter's version), each half's graph digest and the quantization settings; :func:`read_params`
refuses a file made from other ones (:class:`Int8ParamsError`). It does not compare the ONNX
files' bytes: those differ between CPUs (:func:`~tlsim.deploy.onnx_export.graph_digest`), and a
clone on another machine would find its own export "stale".
"""

from __future__ import annotations

import contextlib
import json
import os
import pickle
import tempfile
from pathlib import Path

import numpy as np
import onnx
from onnx import numpy_helper

from tlsim.deploy.onnx_export import ensure_onnx, export_source, graph_digest
from tlsim.deploy.quant import DEFAULT_QUANT, fp16_spans, read_quant
from tlsim.deploy.rknn_build import CALIB_DIR, TARGET, _quiet, calibration_tensors
from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text

PARAMS_FILE = "int8_params.json"
#: Bumped when the extraction or the meaning of the JSON changes (older files are then stale).
#: 2: the ONNX files are identified by their source and graph digest, not their bytes.
PARAMS_VERSION = 2
HALVES = ("backbone", "head")


class Int8ParamsError(TlsimError):
    """The INT8 emulation's parameters are missing, unreadable or were made from other ONNX files."""


def extract_command(model_dir: str | os.PathLike) -> str:
    return f"python -m tlsim.deploy.export --model {model_dir} --int8"


def quant_settings(quant: dict) -> dict:
    """The settings that decide the INT8 graph (the keys of :data:`DEFAULT_QUANT`)."""
    return {k: quant.get(k, DEFAULT_QUANT[k]) for k in DEFAULT_QUANT}


def weight_qparams(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """rknn's per-output-channel asymmetric int8 weight quantization -> (scale, zero_point), float64."""
    flat = np.asarray(w, np.float64).reshape(w.shape[0], -1)
    lo, hi = np.minimum(flat.min(1), 0.0), np.maximum(flat.max(1), 0.0)
    scale = (hi - lo) / 255.0
    scale = np.where(scale > 0, scale, 1.0)
    return scale, np.round(-128.0 - lo / scale)


def fold_residual_kernel(w: np.ndarray) -> np.ndarray:
    """``x + dwconv(x, w)`` as one depthwise kernel: ``w`` + 1 at the centre tap of each channel."""
    w = np.array(w, copy=True)
    w[:, 0, w.shape[2] // 2, w.shape[3] // 2] += 1.0
    return w


# -- rknn-toolkit2 side (extraction only) ----------------------------------------------------------


def rknn_tables(onnx_path: Path, dataset: Path, quant: dict, quiet: bool = True) -> dict:
    """Run rknn's ``hybrid_quantization_step1`` on ``onnx_path`` -> the raw tables (JSON-able).

    ``{"tensors": {rknn name: [scale, zero_point, fused]}, "float16": [rknn names],
    "convs": [[rknn conv output, weight name]], "weights": {name: [scales, zero_points]}}``.
    """
    from rknn.api import RKNN  # lazy: rknn-toolkit2 takes seconds to import; only the extraction needs it

    onnx_path, dataset = Path(onnx_path).resolve(), Path(dataset).resolve()  # the working directory changes
    spans = fp16_spans(onnx_path, quant) or None
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp), _quiet(quiet):
        rk = RKNN(verbose=False)
        rk.config(
            target_platform=TARGET,
            quantized_dtype="w8a8",
            quantized_algorithm=quant["algorithm"],
            quantized_method=quant["method"],
            optimization_level=3,
        )
        try:
            ret = rk.load_onnx(str(onnx_path))
            if ret == 0:
                ret = rk.hybrid_quantization_step1(dataset=str(dataset), custom_hybrid=spans)
        finally:
            rk.release()
        if ret != 0:
            raise Int8ParamsError(
                f"rknn-toolkit2 hybrid_quantization_step1 failed for {onnx_path} (code {ret})",
                "check that the rknn backend builds (python -m tlsim.deploy.evaluate --backend rknn ...)",
            )
        stem = Path(onnx_path).stem
        return parse_rknn_files(
            Path(tmp) / f"{stem}.quantization.cfg", Path(tmp) / f"{stem}.data", Path(tmp) / f"{stem}.model"
        )


def parse_rknn_files(cfg_path: Path, data_path: Path, model_path: Path) -> dict:
    """The raw tables of :func:`rknn_tables` from step 1's three files."""
    import yaml  # lazy: only the extraction reads rknn's YAML

    cfg = yaml.safe_load(Path(cfg_path).read_text())
    with open(data_path, "rb") as fh:
        table = pickle.load(fh)["quant_tab"]  # noqa: S301 -- written by rknn-toolkit2 in our own temp dir
    tensors = {}
    for name, p in cfg["quantize_parameters"].items():
        if p.get("dtype") != "int8" or p.get("qmethod") != "layer" or len(p.get("scale") or []) != 1:
            continue  # float inputs/outputs (their int8 twins X_int8 carry the quantization)
        entry = table.get(name, {})
        fused = entry.get("qmode") == "replace"
        tensors[name] = [float(p["scale"][0]), int(p["zero_point"][0]), fused]
    float16 = sorted(k for k, v in (cfg.get("custom_quantize_layers") or {}).items() if v == "float16")
    graph = onnx.load(str(model_path), load_external_data=False).graph
    convs = [[n.output[0], n.input[1]] for n in graph.node if n.op_type == "Conv"]
    weights = {
        name: [[float(s) for s in v["scale"]], [int(z) for z in v["zero_point"]]]
        for name, v in table.items()
        if v.get("dtype") == "int8" and v.get("qmethod") == "channel"
    }
    return {"tensors": tensors, "float16": float16, "convs": convs, "weights": weights}


# -- mapping onto the float ONNX graph --------------------------------------------------------------


class _Graph:
    """Name lookups on an ONNX graph."""

    def __init__(self, model: onnx.ModelProto) -> None:
        g = model.graph
        self.nodes = {n.name: n for n in g.node}
        self.producer = {o: n for n in g.node for o in n.output}
        self.consumers: dict[str, list] = {}
        for n in g.node:
            for i in n.input:
                self.consumers.setdefault(i, []).append(n)
        self.inputs = {i.name for i in g.input}
        self.outputs = {o.name for o in g.output}
        self.inits = {t.name: t for t in g.initializer}

    def has(self, tensor: str) -> bool:
        return tensor in self.producer or tensor in self.inputs

    def onnx_name(self, rk_name: str) -> str | None:
        """The ONNX tensor holding rknn's tensor ``rk_name``, or None."""
        if self.has(rk_name):
            return rk_name
        if rk_name.endswith("_int8") and rk_name[:-5] in self.inputs | self.outputs:
            return rk_name[:-5]
        node = self.nodes.get(rk_name.split("#")[0]) if "#" in rk_name else None
        if node is None:
            return None
        t = node.output[0]
        while len(self.consumers.get(t, [])) == 1 and self.consumers[t][0].op_type == "Transpose":
            t = self.consumers[t][0].output[0]
        return t

    def constant_add(self, conv) -> object | None:
        """The Add of a per-channel constant that alone reads the conv's output, if there is one."""
        after = self.consumers.get(conv.output[0], [])
        if len(after) == 1 and after[0].op_type == "Add":
            other = [i for i in after[0].input if i != conv.output[0]]
            channels = self.inits[conv.input[1]].dims[0]
            if len(other) == 1 and other[0] in self.inits and np.prod(self.inits[other[0]].dims) == channels:
                return after[0]
        return None

    def residual_add(self, conv) -> object | None:
        """The Add computing ``conv.input[0] + conv(...)``, if that is what reads the conv's output."""
        after = self.consumers.get(conv.output[0], [])
        if len(after) == 1 and after[0].op_type == "Add" and conv.input[0] in after[0].input:
            return after[0]
        return None


def map_half(model: onnx.ModelProto, raw: dict) -> dict:
    """rknn's raw tables of one half (:func:`rknn_tables`) in the float graph's names.

    -> ``{"activations": {tensor: [scale, zero_point]}, "constants": {initializer: [scale, zero_point]},
    "float16": [tensors], "fused": [tensors],
    "weights": [initializers], "weight_overrides": {initializer: [scales, zero_points]},
    "folds": [["residual" | "bias", conv node, add node]], "renamed": {rknn: onnx}, "mapping": {counts}}``.
    """
    g = _Graph(model)
    out: dict = {"activations": {}, "constants": {}, "float16": [], "fused": [], "renamed": {}}
    unmatched = []
    for rk_name, (scale, zp, fused) in raw["tensors"].items():
        if rk_name in g.inits and not g.has(rk_name):  # a LayerNorm's scale or bias: int8 per tensor
            out["constants"][rk_name] = [scale, zp]
            continue
        name = g.onnx_name(rk_name)
        if name is None:
            unmatched.append(rk_name)
            continue
        if name != rk_name:
            out["renamed"][rk_name] = name
        if fused:
            out["fused"].append(name)
        else:
            out["activations"][name] = [scale, zp]
    f16 = [g.onnx_name(n) for n in raw["float16"]]
    out["float16"] = sorted({n for n in f16 if n is not None})
    unmatched += [n for n, m in zip(raw["float16"], f16) if m is None]
    weights, overrides, folds, wmiss = _map_weights(g, raw)
    out.update(weights=weights, weight_overrides=overrides, folds=folds)
    out["mapping"] = {
        "rknn_tensors": len(raw["tensors"]),
        "matched": len(raw["tensors"]) - len([n for n in unmatched if n in raw["tensors"]]),
        "quantized": len(out["activations"]),
        "constants": len(out["constants"]),
        "fused_unquantized": len(out["fused"]),
        "float16_tensors": len(out["float16"]),
        "rknn_weights": len(raw["weights"]),
        "weights_matched": len(weights),
        "weights_by_formula": len(weights) - len(overrides),
        "unmatched": sorted(unmatched + wmiss),
    }
    return out


def _map_weights(g: _Graph, raw: dict) -> tuple[list, dict, list, list]:
    """Conv weights rknn quantizes (int8 per channel) in ONNX names, the folds and the misfits."""
    conv_of = {}
    for n in g.nodes.values():
        if n.op_type == "Conv" and len(n.input) > 1:
            conv_of[n.input[1]] = n
    weights, overrides, folds, missing = [], {}, [], []
    half_precision = set(raw["float16"])
    for rk_out, wname in raw["convs"]:
        if wname not in raw["weights"] or rk_out in half_precision:
            continue  # a float16 conv: its weights stay float16 too
        base = wname[: -len("_new")] if wname.endswith("_new") and wname not in g.inits else wname
        conv = conv_of.get(base)
        if conv is None or base not in g.inits:
            missing.append(wname)
            continue
        w = numpy_helper.to_array(g.inits[base])
        if base != wname:
            add = g.residual_add(conv)
            if add is None:
                missing.append(wname)
                continue
            folds.append(["residual", conv.name, add.name])
            w = fold_residual_kernel(w)
        elif g.onnx_name(rk_out) != conv.output[0]:  # rknn folded a constant add after the conv into its bias
            add = g.constant_add(conv)
            if add is None or add.output[0] != rk_out:
                missing.append(wname)
                continue
            folds.append(["bias", conv.name, add.name])
        weights.append(base)
        scale, zp = weight_qparams(w)
        want_s, want_z = (np.asarray(v, np.float64) for v in raw["weights"][wname])
        if want_s.shape != scale.shape or not (np.allclose(scale, want_s, rtol=1e-5) and np.array_equal(zp, want_z)):
            overrides[base] = raw["weights"][wname]
    return sorted(weights), overrides, folds, missing


# -- the committed JSON ------------------------------------------------------------------------------


def params_path(model_dir: str | os.PathLike) -> Path:
    return Path(model_dir) / "rknn" / PARAMS_FILE


def extract_params(model, model_dir: str | os.PathLike, progress=print, command: str = "") -> dict:
    """Extract both halves' parameters with rknn-toolkit2 and write ``rknn/int8_params.json``."""
    onnx_dir = ensure_onnx(model, model_dir)
    quant = quant_settings(read_quant(model_dir))
    datasets = dict(zip(HALVES, calibration_tensors(model, onnx_dir, CALIB_DIR)))
    record: dict = {
        "version": PARAMS_VERSION,
        "model": model.cfg.name,
        "target": TARGET,
        "toolkit": _toolkit_version(),
        "quant": quant,
        "onnx_source": export_source(model_dir),
        "onnx_graph_sha256": {h: graph_digest(onnx_dir / f"{h}.onnx") for h in HALVES},
        "calibration": f"{CALIB_DIR.name} ({len(Path(datasets['backbone']).read_text().split())} frames)",
        "command": command or extract_command(model_dir),
    }
    for half in HALVES:
        progress(f"int8 {model.cfg.name}: rknn quantization step 1 of the {half}")
        raw = rknn_tables(onnx_dir / f"{half}.onnx", datasets[half], quant)
        record[half] = map_half(onnx.load(str(onnx_dir / f"{half}.onnx")), raw)
        progress(f"int8 {model.cfg.name} {half}: {json.dumps(record[half]['mapping'])}")
    atomic_write_text(params_path(model_dir), json.dumps(record, indent=1) + "\n")
    return record


def _toolkit_version() -> str:
    try:
        from importlib.metadata import version  # lazy: only the extraction records it

        return version("rknn-toolkit2")
    except Exception:  # noqa: BLE001 -- a record field, never a reason to fail
        return "unknown"


def read_params(model_dir: str | os.PathLike, onnx_dir: Path, quant: dict | None = None) -> dict:
    """The model's INT8 parameters, checked against its current ONNX files and quantization settings."""
    path = params_path(model_dir)
    fix = f"extract them: {extract_command(model_dir)} (needs rknn-toolkit2)"
    if not path.is_file():
        raise Int8ParamsError(f"{path} is missing: the int8 backend needs rknn's quantization parameters", fix)
    try:
        params = json.loads(path.read_text(encoding="utf-8"))
        version = params.get("version")
    except (OSError, ValueError, AttributeError) as err:
        raise Int8ParamsError(f"{path} is unreadable ({err})", fix) from None
    if version != PARAMS_VERSION:
        raise Int8ParamsError(f"{path} has version {version}, not {PARAMS_VERSION}", fix)
    try:
        source, graphs = dict(params["onnx_source"]), dict(params["onnx_graph_sha256"])
    except (KeyError, TypeError, ValueError) as err:
        raise Int8ParamsError(f"{path} is unreadable (no {err})", fix) from None
    if source != export_source(model_dir):
        raise Int8ParamsError(f"{path} is stale: it was extracted from other weights or another ONNX exporter", fix)
    for half in HALVES:
        if graphs.get(half) != graph_digest(Path(onnx_dir) / f"{half}.onnx"):
            raise Int8ParamsError(f"{path} is stale: it was extracted from another {half}.onnx graph", fix)
    want = quant_settings(quant if quant is not None else read_quant(model_dir))
    if quant_settings(params.get("quant", {})) != want:
        raise Int8ParamsError(
            f"{path} is stale: it was extracted for quantization {params.get('quant')}, the build uses {want}", fix
        )
    return params
