"""Per-frame accuracy of the selector against the ground-truth ego-lane state."""

from __future__ import annotations

import numpy as np

from tlsim.signals import SignalState


class SelectorStats:
    """Counts correct / wrong / unknown frames and a 6x6 confusion matrix (rows = truth, cols = output).

    Frames where the ego has no governing signal ahead are not counted.
    """

    def __init__(self) -> None:
        self.confusion = np.zeros((len(SignalState), len(SignalState)), dtype=int)

    def update(self, truth: SignalState, output: SignalState) -> None:
        self.confusion[int(truth), int(output)] += 1

    @property
    def frames(self) -> int:
        return int(self.confusion.sum())

    def summary(self) -> dict:
        c = self.confusion
        unknown = int(c[:, int(SignalState.UNKNOWN)].sum())
        correct = int(np.trace(c)) - int(c[int(SignalState.UNKNOWN), int(SignalState.UNKNOWN)])
        n = self.frames
        wrong = n - correct - unknown
        names = [s.name for s in SignalState]
        return {
            "frames": n,
            "correct": correct,
            "wrong": wrong,
            "unknown": unknown,
            "accuracy": round(correct / n, 4) if n else None,
            "confusion": {"labels": names, "matrix": c.tolist()},
        }
