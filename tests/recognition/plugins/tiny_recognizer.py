"""A user's recognizer, as the docs show it: ground-truth boxes of the lit heads, with a fixed score.

Loaded by path (``--perception tests/recognition/plugins/tiny_recognizer.py``); ``make_recognizer``
takes its keyword arguments from ``--perception-arg``, a case's ``perception_args`` or the env's.
"""

from tlsim.recognition import Detection
from tlsim.signals import SignalState


class TinyRecognizer:
    name = "tiny"

    def __init__(self, score: float, min_visibility: float) -> None:
        self.score, self.min_visibility = score, min_visibility
        self.frames = 0

    def reset(self) -> None:
        self.frames = 0

    def infer(self, frame) -> list[Detection]:
        self.frames += 1
        assert frame.image.shape == (384, 640, 3)
        return [
            Detection(tuple(light.box), SignalState[light.state6], self.score)
            for light in frame.lights
            if light.visibility >= self.min_visibility
        ]


def make_recognizer(score: float = 0.9, min_visibility: float = 0.3) -> TinyRecognizer:
    return TinyRecognizer(float(score), float(min_visibility))
