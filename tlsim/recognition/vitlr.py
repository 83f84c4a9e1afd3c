"""The ViTLR recognizer: a trained model folder on the torch, onnx or rknn backend, streaming.

Each :meth:`VitlrRecognizer.infer` call is one new camera frame: the backbone runs on it once,
the ring buffer of the last n frames' features feeds the temporal head
(:class:`tlsim.deploy.runtime.StreamingVitlr`), and the shared post-processing turns the
query outputs into :class:`~tlsim.recognition.base.Detection` objects in frame pixels.

Scores: when the model folder holds a ``calibration.json`` (``python -m tlsim.vitlr.calibrate``),
every detection's score is its calibrated probability of being a real light in that state
(:mod:`tlsim.vitlr.calibration`), on every backend; without the file it is the raw sigmoid of
the state logit. The score threshold always applies to the raw score, so calibration changes
the score values only, never which detections come out.

``python -m tlsim.recognition.vitlr --model models/vitlr3 --data data/stld --split val --backend onnx``
fits that file: :mod:`tlsim.vitlr.calibrate` on this recognizer's detections (any backend).

Per-camera models: a model folder's ``cameras.json`` (``{"tele": "vitlr3_tele"}``) names, for a
rig camera, a sibling model folder whose model reads that camera's stream instead (a model
fine-tuned on telephoto frames, so that the wide camera keeps the release's model unchanged).
Each such model brings its own threshold, calibration and NPU timing; cameras the file does not
name read with this folder's model.
"""

from __future__ import annotations

import copy
import json
import os
import sys
from pathlib import Path

from tlsim.deploy import npu
from tlsim.deploy.onnx_export import ensure_onnx
from tlsim.deploy.quant import read_quant
from tlsim.deploy.runtime import StreamingVitlr, make_backend
from tlsim.errors import ConfigError
from tlsim.recognition.base import Detection
from tlsim.signals import SignalState
from tlsim.vitlr import calibrate
from tlsim.vitlr.calibration import model_calibration
from tlsim.vitlr.data import load_image
from tlsim.vitlr.model import load_model_dir

#: Detections below this score never reach the selector, whatever the model's best-F1 threshold.
MIN_SCORE = 0.05
#: In a model folder: which sibling model folder reads which rig camera (see the module docstring).
CAMERAS_FILE = "cameras.json"


def camera_models(model_dir: str | os.PathLike) -> dict[str, Path]:
    """The per-camera model folders ``model_dir/cameras.json`` names, by camera (``{}`` without it).

    Raises:
        ConfigError: the file is malformed, names a folder that is not a plain sibling name, or a
            folder without a trained model.
    """
    path = Path(model_dir) / CAMERAS_FILE
    if not path.is_file():
        return {}
    fix = 'write {"<camera>": "<sibling model folder>"}, e.g. {"tele": "vitlr3_tele"}, or delete the file'
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ConfigError(f"{path}: unreadable ({type(err).__name__})", fix) from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: not an object of camera -> model folder", fix)
    out = {}
    for camera, name in data.items():
        if not isinstance(name, str) or not name or Path(name).name != name or name in (".", ".."):
            raise ConfigError(f"{path}: camera '{camera}' names {name!r}, not a sibling folder name", fix)
        folder = Path(model_dir).parent / name
        if not (folder / "weights.pt").is_file():
            raise ConfigError(f"{path}: camera '{camera}' names {folder}, which has no trained model", fix)
        out[str(camera)] = folder
    return out


class VitlrRecognizer:
    """A ViTLR model folder (``models/vitlr3``...) as a :class:`~tlsim.recognition.base.Recognizer`.

    Args:
        model_dir: the model folder (``weights.pt``, ``config.json``; ``onnx/`` and ``rknn/`` are
            written or read there).
        backend: ``torch``, ``onnx``, ``rknn`` (INT8 in rknn-toolkit2's simulator) or ``int8``.
        score_threshold: detections whose *raw* score is below it are dropped. Default: the
            best-F1 threshold measured on the test split (``metrics.json``), else 0.3.
        threads: CPU threads of torch / onnxruntime (None: their default).
        progress: callable(str) for start-up progress lines.
        calibrated: apply ``model_dir/calibration.json`` to the scores when the file exists
            (False: raw scores, as the calibration CLI needs them).

    Raises:
        CalibrationError: ``calibration.json`` exists but is corrupt or fits other states.
    """

    def __init__(
        self,
        model_dir: str | os.PathLike,
        backend: str = "rknn",
        score_threshold: float | None = None,
        threads: int | None = None,
        progress=None,
        calibrated: bool = True,
    ) -> None:
        self.model_dir = Path(model_dir)
        self._options = {"threads": threads, "progress": progress, "calibrated": calibrated}
        self.camera_models = camera_models(self.model_dir)  # before the backend: a bad file fails fast
        model, self.meta = load_model_dir(self.model_dir)
        self.cfg = model.cfg
        # read before the backend: a corrupt file fails fast, not after a minute of RKNN build
        self.calibration = model_calibration(self.model_dir, self.cfg.states) if calibrated else None
        self.name = f"{self.cfg.name}-{backend}"
        self.backend_name = backend
        if score_threshold is None:
            score_threshold = self._measured_threshold()
        self.score_threshold = max(MIN_SCORE, float(score_threshold))
        self._model = model
        self.backend = make_backend(backend, model, self.model_dir, threads=threads, progress=progress)
        self.stream = StreamingVitlr(self.backend, self.cfg, score_threshold=self.score_threshold)
        self._states = [_STATE_OF[s] for s in self.cfg.states]

    def _measured_threshold(self) -> float:
        path = self.model_dir / "metrics.json"
        try:
            return float(json.loads(path.read_text(encoding="utf-8"))["score_threshold"])
        except (OSError, ValueError, KeyError, TypeError):
            return 0.3

    def reset(self) -> None:
        self.stream.reset()

    def for_camera(self, camera: str | None = None) -> "VitlrRecognizer":
        """The recognizer for one camera of a rig: the model ``cameras.json`` names for ``camera``
        on the same backend kind, else another stream of this one on the same backend."""
        folder = self.camera_models.get(camera) if camera is not None else None
        if folder is not None:
            return VitlrRecognizer(folder, self.backend_name, **self._options)
        other = copy.copy(self)
        other.stream = StreamingVitlr(self.backend, self.cfg, score_threshold=self.score_threshold)
        return other

    @property
    def history_frames(self) -> int:
        """Frames before the current one the model reads (a camera switch primes them)."""
        return self.stream.history_frames

    def prime(self, frames) -> None:
        """Fill the history from ``frames`` (oldest first) without detecting: see :meth:`StreamingVitlr.prime`."""
        self.stream.prime([f.image for f in frames])

    def infer_image(self, image) -> list[Detection]:
        """Detections for one (H, W, 3) uint8 RGB image, streamed after the previous ones."""
        return self._detections(self.stream.push(image))

    def infer(self, frame) -> list[Detection]:
        """Detections for a :class:`tlsim.render.renderer.Frame`."""
        return self.infer_image(frame.image)

    def encode(self, frame):
        """The backbone half of :meth:`infer` (it reads no history: it may run ahead, in another thread)."""
        return self.stream.encode(frame.image)

    def finish(self, encoded) -> list[Detection]:
        """The head half of :meth:`infer`: ``infer(f)`` is ``finish(encode(f))``, frames finished in order."""
        return self._detections(self.stream.finish(encoded))

    def _detections(self, dets) -> list[Detection]:
        # The stream already applied the threshold to the raw scores; only the values change here.
        scores = dets.scores if self.calibration is None else self.calibration.apply(dets.scores, dets.states)
        return [
            Detection(tuple(float(v) for v in box), self._states[int(s)], float(score))
            for box, s, score in zip(dets.boxes, dets.states, scores)
        ]

    def npu_latency_s(self, chip: str = "rv1126", streaming: bool = True) -> float:
        """The NPU timing model's per-frame latency of this model on ``chip`` [s]: streaming (one
        backbone pass and the head), or the full multi-frame pass (``streaming=False``)."""
        quant = read_quant(self.model_dir)  # the deployed build's float16 layers cost more
        onnx_dir = ensure_onnx(self._model, self.model_dir)
        return npu.estimate(onnx_dir, self.cfg.frames, chip, streaming=streaming, quant=quant)["ms"] / 1e3


_STATE_OF = {
    "red": SignalState.RED,
    "yellow": SignalState.YELLOW,
    "red_yellow": SignalState.RED_YELLOW,
    "green": SignalState.GREEN,
    "off": SignalState.OFF,
    "unknown": SignalState.UNKNOWN,
}


def calibration_detector(args, model_dir: Path):
    """:data:`tlsim.vitlr.calibrate.Detector` of this recognizer on ``args.backend``, raw scores:
    each clip streamed from its start, one frame at a time, as the closed loop feeds it."""
    rec = VitlrRecognizer(
        model_dir, args.backend, threads=args.threads, progress=lambda m: print(m, file=sys.stderr), calibrated=False
    )

    def predict(clip):
        rec.reset()  # each clip is its own video: no history carries over
        return [rec.stream.push(load_image(f.path, clip.image_format)) for f in clip.frames]

    return rec.cfg, rec.meta, rec.score_threshold, predict


def main(argv: list[str] | None = None) -> int:
    """``python -m tlsim.recognition.vitlr``: ``python -m tlsim.vitlr.calibrate`` on this recognizer."""
    parser = calibrate.build_parser(
        prog="python -m tlsim.recognition.vitlr",
        description="Fit models/<name>/calibration.json on the detections of the ViTLR recognizer "
        "(any backend, streaming).\n\n" + (calibrate.__doc__ or ""),
    )
    args = parser.parse_args(argv)
    args.prog = parser.prog
    return calibrate.run(args, calibration_detector)


if __name__ == "__main__":
    sys.exit(main())
