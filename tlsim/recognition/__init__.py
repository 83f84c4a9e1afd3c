"""Recognizers: camera frame in, traffic-light detections out.

Every recognizer (the oracle here, ViTLR on its torch/ONNX/RKNN backends) implements
:class:`Recognizer`, so the loop, the selector and the gym env do not care which one runs.
"""

from tlsim.recognition.base import Detection, Recognizer
from tlsim.recognition.oracle import OracleRecognizer

__all__ = ["Detection", "OracleRecognizer", "Recognizer"]
