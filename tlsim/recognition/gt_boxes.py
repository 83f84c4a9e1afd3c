"""The ``gt-boxes`` recognizer: detections straight from the renderer's ground truth.

It sees every head whose visibility reaches ``min_visibility`` and reports its true state
with score 1 (a flickered-dark lamp is still reported lit: it knows). It keeps the closed loop
testable without a trained model and bounds what perception can achieve through the selector.
"""

from __future__ import annotations

from tlsim.recognition.base import Detection
from tlsim.signals import SignalState


class GtBoxesRecognizer:
    """Ground-truth detections.

    Args:
        min_visibility: heads less visible than this are not reported.
    """

    name = "gt-boxes"

    def __init__(self, min_visibility: float = 0.3) -> None:
        self.min_visibility = min_visibility

    def reset(self) -> None:
        pass

    def infer(self, frame) -> list[Detection]:
        out = []
        for light in frame.lights:
            if light.visibility < self.min_visibility:
                continue
            out.append(Detection(tuple(light.box), SignalState[light.state6], 1.0))
        return out
