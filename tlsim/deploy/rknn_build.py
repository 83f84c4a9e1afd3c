"""INT8 RKNN builds of ViTLR for the ``rv1126b`` NPU, run in rknn-toolkit2's simulator.

rknn-toolkit2 (2.x) cannot target the paper's original RV1126: that chip needs the old
toolkit v1. We target its successor, the **RV1126B**; :mod:`tlsim.deploy.npu` still
estimates latency for both chips.

Two RKNN models are built from the ONNX halves (:mod:`tlsim.deploy.onnx_export`): the backbone
(one frame in) and the temporal head (n feature maps in). Both are quantized ``w8a8`` per
channel. Calibration (:mod:`tlsim.vitlr.calib`): the backbone sees every frame of the
committed set (``models/calib``, 100 frames); the head sees the float backbone's features of
each window of n consecutive frames. The quantization algorithm (and whether rknn's automatic
hybrid quantization keeps some layers in float16) is chosen by measurement
(``python -m tlsim.deploy.export --model M --rknn``) and stored in
``models/<name>/rknn/quant.json`` (:mod:`tlsim.deploy.quant`); the build reads it.

The simulator cannot execute a saved ``.rknn`` file on x86: ``load_onnx`` and ``build`` must
run in the process before ``init_runtime``. So the rknn backend builds at start-up (tens of
seconds, with progress lines). What can be cached is: the ONNX export, and the calibration
tensors (under ``~/.cache/tlsim/rknn``, keyed by the ONNX and calibration contents).
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import onnxruntime as ort

from tlsim.deploy.onnx_export import ensure_onnx
from tlsim.deploy.ort_options import session_options
from tlsim.deploy.quant import RknnBuildError, fp16_spans, read_quant
from tlsim.vitlr.calib import load_calibration
from tlsim.vitlr.data import load_image
from tlsim.vitlr.postprocess import Letterbox, to_input

TARGET = "rv1126b"
CALIB_DIR = Path(__file__).resolve().parents[2] / "models" / "calib"


def cache_root() -> Path:
    # Absolute: the dataset files list these paths, and hybrid builds run in a temporary directory.
    return (Path(os.environ.get("TLSIM_CACHE", Path.home() / ".cache" / "tlsim")) / "rknn").resolve()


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
    img = load_image(path)
    return to_input(Letterbox.fit(img.shape[1], img.shape[0], cfg.input_w, cfg.input_h).apply(img))[None]


def calibration_tensors(model, onnx_dir: Path, calib_dir: Path = CALIB_DIR) -> tuple[Path, Path]:
    """Write (or reuse) the calibration ``.npy`` files -> (backbone dataset.txt, head dataset.txt).

    The head's inputs are the float ONNX backbone's features of the frames, so the head is
    calibrated on what it will be fed (up to the backbone's own INT8 error).
    """
    cfg = model.cfg
    windows = load_calibration(calib_dir)
    files = [p for w in windows for p in w]
    key = _digest(
        onnx_dir / "backbone.onnx",
        onnx_dir / "head.onnx",
        *files,
        extra=f"{cfg.frames}/{cfg.frame_stride}/{cfg.input_w}x{cfg.input_h}",
    )
    folder = cache_root() / f"{cfg.name}-{key}"
    bb_txt, hd_txt = folder / "backbone.txt", folder / "head.txt"
    if bb_txt.is_file() and hd_txt.is_file():
        return bb_txt, hd_txt
    folder.parent.mkdir(parents=True, exist_ok=True)
    # Written into a temporary folder and renamed: an interrupted run leaves no half cache.
    tmp = Path(tempfile.mkdtemp(prefix=".calib-", dir=folder.parent))
    sess = ort.InferenceSession(str(onnx_dir / "backbone.onnx"), session_options(), providers=["CPUExecutionProvider"])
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
        shutil.rmtree(tmp, ignore_errors=True)
    return bb_txt, hd_txt


def build_rknn(onnx_path: Path, dataset: Path, quant: dict, quiet: bool = True):
    """load_onnx + INT8 build (custom hybrid: step 1 and 2) + simulator init_runtime -> the RKNN object."""
    from rknn.api import RKNN  # lazy: rknn-toolkit2 takes about 4 s to import and only the rknn backend needs it

    spans = fp16_spans(onnx_path, quant)
    hint = (
        "re-export the ONNX files (python -m tlsim.deploy.export --model ...) "
        "and check rknn-toolkit2==2.5.0 with onnx 1.18 / protobuf 4.25"
    )
    with _quiet(quiet):
        rk = RKNN(verbose=False)
        rk.config(
            target_platform=TARGET,
            quantized_dtype="w8a8",
            quantized_algorithm=quant["algorithm"],
            quantized_method=quant["method"],
            optimization_level=3,
        )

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
                check(
                    "hybrid_quantization_step1", rk.hybrid_quantization_step1(dataset=str(dataset), custom_hybrid=spans)
                )
                rk.release()
                rk = RKNN(verbose=False)
                stem = onnx_path.stem
                check(
                    "hybrid_quantization_step2",
                    rk.hybrid_quantization_step2(
                        model_input=f"{stem}.model",
                        data_input=f"{stem}.data",
                        model_quantization_cfg=f"{stem}.quantization.cfg",
                    ),
                )
        check("init_runtime", rk.init_runtime())
    return rk


class RknnBackend:
    """The INT8 model in rknn-toolkit2's simulator: backbone and head as two RKNN runtimes."""

    name = "rknn"

    def __init__(self, backbone_rknn, head_rknn, frames: int, quant: dict) -> None:
        self._bb, self._hd, self.frames, self.quant = backbone_rknn, head_rknn, frames, quant

    @classmethod
    def build(
        cls, model, model_dir: str | os.PathLike, progress=None, quant: dict | None = None, calib_dir: Path = CALIB_DIR
    ) -> "RknnBackend":
        """Export ONNX if needed, calibrate and build both halves, start the simulator."""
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
            out = self._hd.inference(
                inputs=[np.ascontiguousarray(f, dtype=np.float32) for f in feats], data_format=["nchw"] * len(feats)
            )
        if len(out) != 2:
            raise RknnBuildError(
                f"the rknn head gave {len(out)} outputs, not 2 (boxes, logits)",
                "rknn folds constant outputs away: export a trained model, not a fresh one",
            )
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
                raise RknnBuildError(
                    f"rknn accuracy_analysis failed for the {name} (code {ret})",
                    "rebuild the model; the analysis needs the build in this process",
                )
            report = snap / "error_analysis.txt"
            if report.is_file():
                dest = out_dir / f"{name}_error_analysis.txt"
                shutil.copyfile(report, dest)
                written[name] = dest.stat().st_size
    return written
