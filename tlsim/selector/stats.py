"""Per-frame accuracy of the selector against the ground-truth ego-lane state, and its false goes."""

from __future__ import annotations

from typing import Optional

import numpy as np

from tlsim.selector.falsego import GoStats
from tlsim.signals import SignalState


class SelectorStats:
    """Counts correct / wrong / unknown frames and a 6x6 confusion matrix (rows = truth, cols = output).

    Frames where the ego has no governing signal ahead are not counted. Frames given a time also
    feed :class:`~tlsim.selector.falsego.GoStats` (false goes, green-start delays).
    """

    def __init__(self) -> None:
        self.confusion = np.zeros((len(SignalState), len(SignalState)), dtype=int)
        self.go = GoStats()

    def update(
        self,
        truth: SignalState,
        output: SignalState,
        t_s: Optional[float] = None,
        distance_m: Optional[float] = None,
        cause: Optional[tuple] = None,
        line: Optional[str] = None,
    ) -> bool:
        """Count one scored frame; returns whether it is a false go (see :class:`GoStats`)."""
        self.confusion[int(truth), int(output)] += 1
        if t_s is None:
            return False
        return self.go.update(t_s, truth, output, distance_m, cause, line)

    def gap(self) -> None:
        """A frame that is not scored (see :meth:`GoStats.gap`)."""
        self.go.gap()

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
            **self.go.summary(),
        }
