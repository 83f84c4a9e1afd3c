"""The ViTLR recognizer: a trained model folder on the torch, onnx or rknn backend, streaming.

Each :meth:`VitlrRecognizer.infer` call is one new camera frame: the backbone runs on it once,
the ring buffer of the last n frames' features feeds the temporal head
(:class:`tlsim.deploy.runtime.StreamingVitlr`), and the shared post-processing turns the
query outputs into :class:`~tlsim.recognition.base.Detection` objects in frame pixels.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from tlsim.deploy import npu
from tlsim.deploy.onnx_export import ensure_onnx
from tlsim.deploy.quant import read_quant
from tlsim.deploy.runtime import StreamingVitlr, make_backend
from tlsim.recognition.base import Detection
from tlsim.signals import SignalState
from tlsim.vitlr.model import load_model_dir

#: Detections below this score never reach the selector, whatever the model's best-F1 threshold.
MIN_SCORE = 0.05


class VitlrRecognizer:
    """A ViTLR model folder (``models/vitlr3``...) as a :class:`~tlsim.recognition.base.Recognizer`.

    Args:
        model_dir: the model folder (``weights.pt``, ``config.json``; ``onnx/`` and ``rknn/`` are
            written or read there).
        backend: ``torch``, ``onnx`` or ``rknn`` (INT8 in rknn-toolkit2's simulator).
        score_threshold: detections scoring below it are dropped. Default: the best-F1 threshold
            measured on the test split (``metrics.json``), else 0.3.
        threads: CPU threads of torch / onnxruntime (None: their default).
        progress: callable(str) for start-up progress lines.
    """

    def __init__(
        self,
        model_dir: str | os.PathLike,
        backend: str = "rknn",
        score_threshold: float | None = None,
        threads: int | None = None,
        progress=None,
    ) -> None:
        self.model_dir = Path(model_dir)
        model, self.meta = load_model_dir(self.model_dir)
        self.cfg = model.cfg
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
        return [
            Detection(tuple(float(v) for v in box), self._states[int(s)], float(score))
            for box, s, score in zip(dets.boxes, dets.states, dets.scores)
        ]

    def npu_latency_s(self, chip: str = "rv1126") -> float:
        """The NPU timing model's per-frame (streaming) latency of this model on ``chip`` [s]."""
        quant = read_quant(self.model_dir)  # the deployed build's float16 layers cost more
        return npu.estimate(ensure_onnx(self._model, self.model_dir), self.cfg.frames, chip, quant=quant)["ms"] / 1e3


_STATE_OF = {
    "red": SignalState.RED,
    "yellow": SignalState.YELLOW,
    "red_yellow": SignalState.RED_YELLOW,
    "green": SignalState.GREEN,
    "off": SignalState.OFF,
    "unknown": SignalState.UNKNOWN,
}
