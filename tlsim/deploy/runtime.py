"""Streaming ViTLR inference on four backends: ``torch``, ``onnx``, ``rknn`` and ``int8``.

Every backend exposes the two halves of the network with numpy in and out:

* ``backbone(x)``: x float32 (1, 3, H, W) RGB in [0, 1] -> features (1, 2 D_f, H/8, W/8);
* ``head(feats)``: n feature maps, oldest first -> ``(boxes (1, 4, qh, qw), logits (1, l + 1, qh, qw))``.

:class:`StreamingVitlr` runs the backbone once per new frame, keeps the last
``(n - 1) * frame_stride + 1`` feature maps in a ring buffer and feeds the n it needs to the
head. Before the buffer is full the first frame's features stand in for the missing past (as
:func:`tlsim.vitlr.data.frame_window` does in training and evaluation), so the stream gives
the same output as the full model run on the same window. Decoding is
:func:`tlsim.vitlr.postprocess.decode`, shared by all backends.

The ``rknn`` backend is rknn-toolkit2's simulator executing the INT8 model for ``rv1126b`` (see
:mod:`tlsim.deploy.rknn_build`); it is built from the ONNX files at start-up because the
simulator cannot run a saved ``.rknn`` file on x86. The ``int8`` backend runs the same INT8 graph
(rknn's quantization parameters, extracted once into ``rknn/int8_params.json``) as a QDQ model in
onnxruntime, about as fast as ``onnx`` and without rknn-toolkit2 (see :mod:`tlsim.deploy.int8`).
"""

from __future__ import annotations

import collections
import os
from pathlib import Path

import numpy as np
import onnxruntime as ort
import torch

from tlsim.deploy.int8 import Int8Backend
from tlsim.deploy.onnx_export import ensure_onnx
from tlsim.deploy.ort_options import session_options
from tlsim.deploy.rknn_build import RknnBackend
from tlsim.errors import ConfigError
from tlsim.vitlr.postprocess import Detections, Letterbox, decode, maps_to_queries, to_input

BACKENDS = ("torch", "onnx", "rknn", "int8")


class TorchBackend:
    """The float32 PyTorch model (``torch.no_grad``), ``threads`` CPU threads (None: torch's default)."""

    name = "torch"

    def __init__(self, model, threads: int | None = None) -> None:
        if threads:
            torch.set_num_threads(int(threads))
        self.model = model.eval()

    def backbone(self, x: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.model.backbone(torch.from_numpy(np.ascontiguousarray(x))).numpy()

    def head(self, feats) -> tuple[np.ndarray, np.ndarray]:
        with torch.no_grad():
            boxes, logits = self.model.temporal_head.forward_maps([torch.from_numpy(f) for f in feats])
        return boxes.numpy(), logits.numpy()


class OnnxBackend:
    """onnxruntime on ``backbone.onnx`` and ``head.onnx`` (float32, CPU)."""

    name = "onnx"

    def __init__(self, onnx_dir: str | os.PathLike, threads: int | None = None) -> None:
        onnx_dir = Path(onnx_dir)
        opts = session_options(threads)
        self._bb = ort.InferenceSession(str(onnx_dir / "backbone.onnx"), opts, providers=["CPUExecutionProvider"])
        self._hd = ort.InferenceSession(str(onnx_dir / "head.onnx"), opts, providers=["CPUExecutionProvider"])
        self._head_inputs = [i.name for i in self._hd.get_inputs()]

    def backbone(self, x: np.ndarray) -> np.ndarray:
        return self._bb.run(None, {"frame": np.ascontiguousarray(x, dtype=np.float32)})[0]

    def head(self, feats) -> tuple[np.ndarray, np.ndarray]:
        boxes, logits = self._hd.run(None, dict(zip(self._head_inputs, feats)))
        return boxes, logits


class StreamingVitlr:
    """Frame in, :class:`Detections` out, with the per-frame backbone cache.

    Args:
        backend: a backend object (``backbone``, ``head``).
        cfg: the model's :class:`tlsim.vitlr.config.VitlrConfig`.
        score_threshold: detections scoring below it are dropped.
        max_detections: at most this many per frame.
    """

    def __init__(self, backend, cfg, score_threshold: float = 0.05, max_detections: int = 50) -> None:
        self.backend, self.cfg = backend, cfg
        self.score_threshold, self.max_detections = float(score_threshold), int(max_detections)
        self._span = (cfg.frames - 1) * cfg.frame_stride + 1
        self._buffer: collections.deque = collections.deque(maxlen=self._span)
        self._letterbox: Letterbox | None = None

    def reset(self) -> None:
        """Forget the frame history (a new clip or episode)."""
        self._buffer.clear()
        self._letterbox = None

    @property
    def history_frames(self) -> int:
        """Frames before the current one that the head reads (the cache's span less one)."""
        return self._span - 1

    def prime(self, images) -> None:
        """Start afresh from ``images`` (oldest first): their features fill the cache, with no head pass.

        A camera switch does this with the new camera's last frames, so that the next
        :meth:`push` reads a full window of that camera: one full multi-frame pass.
        """
        self.reset()
        for image in list(images)[-self.history_frames :] if self.history_frames else []:
            letterbox, feats = self.encode(image)
            self._letterbox = letterbox
            self._buffer.append(feats)

    def window(self) -> list[np.ndarray]:
        """The n cached feature maps the head reads now, oldest first."""
        buf = list(self._buffer)
        buf = [buf[0]] * (self._span - len(buf)) + buf  # start-up: the first frame stands in for the past
        return buf[:: self.cfg.frame_stride]

    def push(self, image: np.ndarray) -> Detections:
        """Detections for ``image`` (H, W, 3) uint8 RGB, given the frames pushed before it."""
        return self.finish(self.encode(image))

    def encode(self, image: np.ndarray) -> tuple[Letterbox, np.ndarray]:
        """The backbone half of :meth:`push`: ``image``'s letterbox and feature map.

        It reads no history, so it may run a frame ahead of :meth:`finish`, in another thread:
        ``push(image)`` is ``finish(encode(image))``, the frames finished in order.
        """
        image = np.asarray(image)
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise ConfigError(
                f"ViTLR expects an (H, W, 3) uint8 RGB frame, got {image.shape} {image.dtype}",
                "pass the renderer's Frame.image (or a decoded RGB image)",
            )
        h, w = image.shape[:2]
        letterbox = Letterbox.fit(w, h, self.cfg.input_w, self.cfg.input_h)
        return letterbox, self.backend.backbone(to_input(letterbox.apply(image))[None])

    def finish(self, encoded: tuple[Letterbox, np.ndarray]) -> Detections:
        """The head half of :meth:`push`: the encoded frame joins the history and the head reads the window."""
        letterbox, feats = encoded
        if self._letterbox is None or (self._letterbox.src_w, self._letterbox.src_h) != (
            letterbox.src_w,
            letterbox.src_h,
        ):
            self._letterbox = letterbox
            self._buffer.clear()
        self._buffer.append(feats)
        boxes, logits = self.backend.head(self.window())
        qb, ql = maps_to_queries(np.asarray(boxes, np.float32), np.asarray(logits, np.float32))
        return decode(qb[0], ql[0], self._letterbox, self.score_threshold, self.max_detections, self.cfg.nms_iou)


def make_backend(
    name: str, model, model_dir: str | os.PathLike, threads: int | None = None, progress=None, quant: dict | None = None
):
    """The backend ``name`` for a loaded model from ``model_dir``.

    Args:
        name: ``torch``, ``onnx``, ``rknn`` or ``int8``.
        model: the :class:`tlsim.vitlr.model.Vitlr` (loaded with ``load_model_dir``).
        model_dir: its folder (ONNX exports and the RKNN quantization choice live under it).
        threads: CPU threads for torch / onnxruntime.
        progress: callable(str) for start-up progress lines (the rknn build takes a while).
        quant: rknn quantization settings overriding ``<model_dir>/rknn/quant.json`` (``int8``: they
            must be those its parameters were extracted for).
    """
    if name == "torch":
        return TorchBackend(model, threads)
    if name == "onnx":
        return OnnxBackend(ensure_onnx(model, model_dir), threads)
    if name == "rknn":
        return RknnBackend.build(model, model_dir, progress=progress, quant=quant)
    if name == "int8":
        return Int8Backend.build(model, model_dir, threads, progress=progress, quant=quant)
    raise ConfigError(f"unknown ViTLR backend {name!r}", f"use one of: {', '.join(BACKENDS)}")
