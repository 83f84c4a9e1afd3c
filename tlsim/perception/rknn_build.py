"""INT8 RKNN builds of ViTLR for the ``rv1126b`` NPU, run in rknn-toolkit2's simulator.

rknn-toolkit2 (2.x) cannot target the paper's original RV1126: that chip needs the old
toolkit v1. We target its successor, the **RV1126B**; :mod:`tlsim.perception.npu` still
estimates latency for both chips.

Two RKNN models are built from the ONNX halves (:mod:`tlsim.perception.export`): the backbone
(one frame in) and the temporal head (n feature maps in). Both are quantized ``w8a8`` per
channel. Calibration (:mod:`tlsim.perception.calib`): the backbone sees every frame of the
committed set (``models/calib``, 100 frames); the head sees the float backbone's features of
each window of n consecutive frames. The quantization algorithm (and whether rknn's automatic
hybrid quantization keeps some layers in float16) is chosen by measurement
(``python -m tlsim.perception.export --model M --rknn``) and stored in
``models/<name>/rknn/quant.json``; the build reads it.

The simulator cannot execute a saved ``.rknn`` file on x86: ``load_onnx`` and ``build`` must
run in the process before ``init_runtime``. So the rknn backend builds at start-up (tens of
seconds, with progress lines). What can be cached is: the ONNX export, and the calibration
tensors (under ``~/.cache/tlsim/rknn``, keyed by the ONNX and calibration contents).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

import numpy as np

from tlsim.errors import TlsimError

TARGET = "rv1126b"
CALIB_DIR = Path(__file__).resolve().parents[2] / "models" / "calib"
QUANT_FILE = "quant.json"
DEFAULT_QUANT = {"algorithm": "normal", "method": "channel", "auto_hybrid": False, "fp16_through": "", "head_fp16": "",
                 "fp16_from": ""}
#: Backbone stages, input first, that custom hybrid quantization can keep in float16: with
#: ``fp16_through = "dark2"`` every layer from the frame through the end of dark2 runs in float16;
#: with ``fp16_from = "dark2"`` as well, only dark2's layers do (the stem stays INT8).
FP16_STAGES = ("stem", "dark2", "dark3", "dark4")
ALGORITHMS = ("normal", "kl_divergence", "mmse")


class RknnBuildError(TlsimError):
    """rknn-toolkit2 refused to load, build or initialise a model."""


def cache_root() -> Path:
    # Absolute: the dataset files list these paths, and hybrid builds run in a temporary directory.
    return (Path(os.environ.get("TLSIM_CACHE", Path.home() / ".cache" / "tlsim")) / "rknn").resolve()


def read_quant(model_dir: str | os.PathLike) -> dict:
    """The model's chosen quantization settings (defaults where no choice was measured)."""
    path = Path(model_dir) / "rknn" / QUANT_FILE
    if not path.is_file():
        return dict(DEFAULT_QUANT)
    data = json.loads(path.read_text(encoding="utf-8"))
    return {**DEFAULT_QUANT, **{k: data[k] for k in DEFAULT_QUANT if k in data}}


def _digest(*paths: Path, extra: str = "") -> str:
    h = hashlib.sha256(extra.encode())
    for p in paths:
        h.update(Path(p).read_bytes())
    return h.hexdigest()[:16]


@contextlib.contextmanager
def _quiet(enabled: bool = True):
    """rknn-toolkit2 prints progress bars and warnings on stdout/stderr (fd level): hide them."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    sys.stderr.flush()
    saved = os.dup(1), os.dup(2)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        os.dup2(null.fileno(), 2)
        try:
            yield
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            os.close(saved[0])
            os.close(saved[1])


def frame_input(path, cfg) -> np.ndarray:
    """An image file as the network input (1, 3, H, W) float32, letterboxed to ``cfg``'s size."""
    from tlsim.perception.data import load_image
    from tlsim.perception.postprocess import Letterbox, to_input

    img = load_image(path)
    return to_input(Letterbox.fit(img.shape[1], img.shape[0], cfg.input_w, cfg.input_h).apply(img))[None]


def calibration_tensors(model, onnx_dir: Path, calib_dir: Path = CALIB_DIR) -> tuple[Path, Path]:
    """Write (or reuse) the calibration ``.npy`` files -> (backbone dataset.txt, head dataset.txt).

    The head's inputs are the float ONNX backbone's features of the frames, so the head is
    calibrated on what it will be fed (up to the backbone's own INT8 error).
    """
    import onnxruntime as ort

    from tlsim.perception.calib import load_calibration

    cfg = model.cfg
    windows = load_calibration(calib_dir)
    files = [p for w in windows for p in w]
    key = _digest(onnx_dir / "backbone.onnx", onnx_dir / "head.onnx", *files,
                  extra=f"{cfg.frames}/{cfg.frame_stride}/{cfg.input_w}x{cfg.input_h}")
    folder = cache_root() / f"{cfg.name}-{key}"
    bb_txt, hd_txt = folder / "backbone.txt", folder / "head.txt"
    if bb_txt.is_file() and hd_txt.is_file():
        return bb_txt, hd_txt
    folder.parent.mkdir(parents=True, exist_ok=True)
    # Written into a temporary folder and renamed: an interrupted run leaves no half cache.
    tmp = Path(tempfile.mkdtemp(prefix=".calib-", dir=folder.parent))
    sess = ort.InferenceSession(str(onnx_dir / "backbone.onnx"), providers=["CPUExecutionProvider"])
    bb_lines, hd_lines = [], []
    for w, paths in enumerate(windows):
        feats = []
        for k, path in enumerate(paths):
            x = frame_input(path, cfg)
            name = f"frame_{w:02d}_{k}.npy"
            np.save(tmp / name, x)
            bb_lines.append(str(folder / name))
            feats.append(sess.run(None, {"frame": x})[0])
        span = (cfg.frames - 1) * cfg.frame_stride + 1
        # Every full n-frame window inside the calibration window (n = 1: every frame).
        for t in range(span - 1, len(feats)):
            names = []
            for j, k in enumerate(range(t - span + 1, t + 1, cfg.frame_stride)):
                name = f"feat_{w:02d}_{t}_{j}.npy"
                np.save(tmp / name, feats[k])
                names.append(str(folder / name))
            hd_lines.append(" ".join(names))
        if span > len(feats):  # a window shorter than the model's span: repeat the first frame
            names = []
            for j in range(cfg.frames):
                name = f"feat_{w:02d}_pad_{j}.npy"
                np.save(tmp / name, feats[max(0, len(feats) - 1 - (cfg.frames - 1 - j) * cfg.frame_stride)])
                names.append(str(folder / name))
            hd_lines.append(" ".join(names))
    (tmp / "backbone.txt").write_text("\n".join(bb_lines) + "\n")
    (tmp / "head.txt").write_text("\n".join(hd_lines) + "\n")
    try:
        os.replace(tmp, folder)
    except OSError:  # another process finished the same cache first
        import shutil

        shutil.rmtree(tmp, ignore_errors=True)
    return bb_txt, hd_txt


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
            raise RknnBuildError(f"{key} {stage!r} is not a backbone stage", f"use one of {', '.join(FP16_STAGES)} or ''")
    if start and (not through or FP16_STAGES.index(start) > FP16_STAGES.index(through)):
        raise RknnBuildError(f"fp16_from {start!r} does not come before fp16_through {through!r}",
                             "set fp16_through to fp16_from's stage or a later one")
    if head not in ("", "outputs"):
        raise RknnBuildError(f"head_fp16 {head!r} is unknown", "use 'outputs' or ''")
    return start, through, head


def _graph(onnx_path: Path):
    import onnx

    return onnx.load(str(onnx_path), load_external_data=False).graph


def _spans(graph, through: str, head: str, start: str = "") -> list[list[str]]:
    spans = []
    if through:
        last = [n.output[0] for n in graph.node if n.name.startswith(f"/darknet/{through}/")]
        # The stages run in sequence: the first node of stage ``start`` reads the previous stage's output.
        first = next((n.input[0] for n in graph.node if n.name.startswith(f"/darknet/{start}/")), None) if start else \
            graph.input[0].name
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


def build_rknn(onnx_path: Path, dataset: Path, quant: dict, quiet: bool = True):
    """load_onnx + INT8 build (custom hybrid: step 1 and 2) + simulator init_runtime -> the RKNN object."""
    from rknn.api import RKNN

    spans = fp16_spans(onnx_path, quant)
    hint = ("re-export the ONNX files (python -m tlsim.perception.export --model ...) "
            "and check rknn-toolkit2==2.5.0 with onnx 1.18 / protobuf 4.25")
    with _quiet(quiet):
        rk = RKNN(verbose=False)
        rk.config(target_platform=TARGET, quantized_dtype="w8a8", quantized_algorithm=quant["algorithm"],
                  quantized_method=quant["method"], optimization_level=3)

        def check(name, ret):
            if ret != 0:
                rk.release()
                raise RknnBuildError(f"rknn-toolkit2 {name} failed for {onnx_path} (code {ret})", hint)

        check("load_onnx", rk.load_onnx(str(onnx_path)))
        if not spans:
            check("build", rk.build(do_quantization=True, dataset=str(dataset), auto_hybrid=bool(quant["auto_hybrid"])))
        else:
            # Custom hybrid quantization writes its intermediate files into the working directory.
            dataset = Path(dataset).resolve()  # the working directory changes below (a relative TLSIM_CACHE)
            with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
                check("hybrid_quantization_step1", rk.hybrid_quantization_step1(dataset=str(dataset), custom_hybrid=spans))
                rk.release()
                rk = RKNN(verbose=False)
                stem = onnx_path.stem
                check("hybrid_quantization_step2", rk.hybrid_quantization_step2(
                    model_input=f"{stem}.model", data_input=f"{stem}.data", model_quantization_cfg=f"{stem}.quantization.cfg"))
        check("init_runtime", rk.init_runtime())
    return rk


class RknnBackend:
    """The INT8 model in rknn-toolkit2's simulator: backbone and head as two RKNN runtimes."""

    name = "rknn"

    def __init__(self, backbone_rknn, head_rknn, frames: int, quant: dict) -> None:
        self._bb, self._hd, self.frames, self.quant = backbone_rknn, head_rknn, frames, quant

    @classmethod
    def build(cls, model, model_dir: str | os.PathLike, progress=None, quant: dict | None = None,
              calib_dir: Path = CALIB_DIR) -> "RknnBackend":
        """Export ONNX if needed, calibrate and build both halves, start the simulator."""
        from tlsim.perception.runtime import ensure_onnx

        say = progress or (lambda msg: None)
        quant = {**read_quant(model_dir), **(quant or {})}
        t0 = time.perf_counter()
        onnx_dir = ensure_onnx(model, model_dir)
        say(f"rknn {model.cfg.name}: calibration tensors ({calib_dir.name})")
        bb_txt, hd_txt = calibration_tensors(model, onnx_dir, calib_dir)
        say(f"rknn {model.cfg.name}: INT8 build of the backbone for {TARGET} ({quant['algorithm']})")
        bb = build_rknn(onnx_dir / "backbone.onnx", bb_txt, quant)
        say(f"rknn {model.cfg.name}: INT8 build of the temporal head ({model.cfg.frames} frames)")
        hd = build_rknn(onnx_dir / "head.onnx", hd_txt, quant)
        say(f"rknn {model.cfg.name}: simulator ready in {time.perf_counter() - t0:.0f} s")
        return cls(bb, hd, model.cfg.frames, quant)

    def backbone(self, x: np.ndarray) -> np.ndarray:
        with _quiet():
            out = self._bb.inference(inputs=[np.ascontiguousarray(x, dtype=np.float32)], data_format="nchw")
        return np.asarray(out[0], dtype=np.float32)

    def head(self, feats) -> tuple[np.ndarray, np.ndarray]:
        with _quiet():
            out = self._hd.inference(inputs=[np.ascontiguousarray(f, dtype=np.float32) for f in feats],
                                     data_format=["nchw"] * len(feats))
        if len(out) != 2:
            raise RknnBuildError(f"the rknn head gave {len(out)} outputs, not 2 (boxes, logits)",
                                 "rknn folds constant outputs away: export a trained model, not a fresh one")
        return np.asarray(out[0], dtype=np.float32), np.asarray(out[1], dtype=np.float32)

    def release(self) -> None:
        for rk in (self._bb, self._hd):
            with contextlib.suppress(Exception), _quiet():
                rk.release()


def accuracy_analysis(backend: RknnBackend, sample: list[np.ndarray], feats: list[np.ndarray], out_dir: Path) -> dict:
    """rknn's per-layer accuracy analysis (simulator INT8 vs float) of both halves.

    Writes ``backbone_error_analysis.txt`` and ``head_error_analysis.txt`` into ``out_dir`` and
    returns the sizes of what it wrote. ``sample`` is one backbone input, ``feats`` one head window.
    """
    import shutil

    out_dir.mkdir(parents=True, exist_ok=True)
    written = {}
    for name, rk, inputs in (("backbone", backend._bb, sample), ("head", backend._hd, feats)):
        with tempfile.TemporaryDirectory() as tmp:
            paths = []
            for k, arr in enumerate(inputs):
                p = Path(tmp) / f"in_{k}.npy"
                np.save(p, arr)
                paths.append(str(p))
            snap = Path(tmp) / "snapshot"
            with _quiet():
                ret = rk.accuracy_analysis(inputs=paths, output_dir=str(snap))
            if ret != 0:
                raise RknnBuildError(f"rknn accuracy_analysis failed for the {name} (code {ret})",
                                     "rebuild the model; the analysis needs the build in this process")
            report = snap / "error_analysis.txt"
            if report.is_file():
                dest = out_dir / f"{name}_error_analysis.txt"
                shutil.copyfile(report, dest)
                written[name] = dest.stat().st_size
    return written
