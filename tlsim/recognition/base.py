"""The recognizer interface and its detection type."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from tlsim.signals import SignalState


@dataclass(frozen=True)
class Detection:
    """One detected traffic light.

    Attributes:
        box: ``(u0, v0, u1, v1)`` [px] in the camera frame.
        state: recognised state.
        score: confidence in [0, 1]. For ViTLR with a ``calibration.json`` in its model folder,
            the calibrated probability that this is a real light in this state (fitted on the val
            split by ``python -m tlsim.vitlr.calibrate``); without the file, the raw sigmoid of
            the state logit, which ranks detections but is no probability. Other recognizers
            document their own (ground-truth boxes: 1).
    """

    box: tuple[float, float, float, float]
    state: SignalState
    score: float

    @property
    def center(self) -> tuple[float, float]:
        return 0.5 * (self.box[0] + self.box[2]), 0.5 * (self.box[1] + self.box[3])


class Recognizer(Protocol):
    """Frame in, detections out. ``reset`` clears temporal state (the frame history) between episodes."""

    name: str

    def reset(self) -> None: ...

    def infer(self, frame) -> list[Detection]:
        """Detections for ``frame`` (a :class:`tlsim.render.renderer.Frame`)."""
        ...
