"""Recognizers: camera frame in, traffic-light detections out.

Every recognizer (``gt-boxes`` here, ViTLR on its torch/ONNX/RKNN backends, a user's file loaded
by path) implements :class:`Recognizer`, so the loop, the selector and the gym env do not care
which one runs. :mod:`tlsim.recognition.pipeline` delays their results as the camera -> NPU path
would; :mod:`tlsim.recognition.noise_model` is the error model that stands in for all of it.
"""

from tlsim.recognition.base import Detection, Recognizer
from tlsim.recognition.gt_boxes import GtBoxesRecognizer

__all__ = ["Detection", "GtBoxesRecognizer", "Recognizer"]
