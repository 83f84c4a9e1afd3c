"""Per-frame accuracy of the selector against the ground-truth ego-lane state, and its false goes."""

from __future__ import annotations

import bisect
from typing import Optional

import numpy as np

from tlsim.selector.falsego import GoStats
from tlsim.signals import SignalState

#: Edges of the distance bins [m]: 0-50, 50-100, 100-150 and 150-200 m. The distance is the ego's
#: distance to its governing stop line along the route (the signal heads stand at or past the line,
#: so they are at least this far). A bin holds its lower edge (50.0 m is in 50-100); the last bin
#: holds 200.0 m too; past 200 m a frame is not binned. A line the ego has just crossed (it governs
#: for a few metres more, at a negative distance) counts in the first bin.
DISTANCE_BINS_M = (0, 50, 100, 150, 200)
#: The bins' names, the keys of ``by_distance``: ``"0-50"``, ``"50-100"``, ``"100-150"``, ``"150-200"``.
DISTANCE_BIN_LABELS = tuple(f"{lo}-{hi}" for lo, hi in zip(DISTANCE_BINS_M, DISTANCE_BINS_M[1:]))
_FRAMES, _CORRECT, _UNKNOWN = range(3)


def distance_bin(distance_m: float) -> Optional[int]:
    """Index into :data:`DISTANCE_BINS_M`'s bins of a distance to the stop line [m]; None past the last edge."""
    if distance_m > DISTANCE_BINS_M[-1]:
        return None
    i = bisect.bisect_right(DISTANCE_BINS_M, distance_m) - 1
    return min(max(i, 0), len(DISTANCE_BIN_LABELS) - 1)


def _counts(frames: int, correct: int, unknown: int) -> dict:
    return {
        "frames": frames,
        "correct": correct,
        "wrong": frames - correct - unknown,
        "unknown": unknown,
        "accuracy": round(correct / frames, 4) if frames else None,
    }


class SelectorStats:
    """Counts correct / wrong / unknown frames and a 6x6 confusion matrix (rows = truth, cols = output).

    Frames where the ego has no governing signal ahead are not counted. Frames given a time also
    feed :class:`~tlsim.selector.falsego.GoStats` (false goes, green-start delays). The distance
    bins (:meth:`update_distance`, :data:`DISTANCE_BINS_M`) are counted apart, over a longer range
    than the headline figures: they never change those.
    """

    def __init__(self) -> None:
        self.confusion = np.zeros((len(SignalState), len(SignalState)), dtype=int)
        self.go = GoStats()
        #: Per distance bin: frames, correct, unknown (wrong = frames - correct - unknown).
        self.by_distance = np.zeros((len(DISTANCE_BIN_LABELS), 3), dtype=int)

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

    def update_distance(self, truth: Optional[SignalState], output: SignalState, distance_m: float) -> None:
        """Count one frame in its distance bin (``distance_m`` to the governing stop line [m]).

        The same rule as the headline: correct is ``output == truth`` with a known truth, unknown is
        an UNKNOWN output, the rest are wrong. A frame without a truth, or past the last bin, is not counted.
        """
        i = None if truth is None else distance_bin(distance_m)
        if i is None:
            return
        row = self.by_distance[i]
        row[_FRAMES] += 1
        if output == SignalState.UNKNOWN:
            row[_UNKNOWN] += 1
        elif output == truth and truth != SignalState.UNKNOWN:
            row[_CORRECT] += 1

    def gap(self, t_s: Optional[float] = None, truth: Optional[SignalState] = None) -> None:
        """A frame that is not scored (see :meth:`GoStats.gap`)."""
        self.go.gap(t_s, truth)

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
            "by_distance": self.distance_summary(),
        }

    def distance_summary(self) -> dict:
        """``{"0-50": {"frames", "correct", "wrong", "unknown", "accuracy"}, ...}``; accuracy None for an empty bin."""
        return {
            label: _counts(int(row[_FRAMES]), int(row[_CORRECT]), int(row[_UNKNOWN]))
            for label, row in zip(DISTANCE_BIN_LABELS, self.by_distance)
        }
