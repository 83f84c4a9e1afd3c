"""False "go" and the cost of caution: what the ego-lane state tells a stopping car, against the truth.

**A false go** is a frame whose shown state lets a car go when the truth does not:

- GREEN or YELLOW shown while the truth is RED or RED_YELLOW;
- GREEN shown while the truth is YELLOW.

A camera cannot report a change before it happens: when the truth turns GREEN -> YELLOW or
YELLOW -> RED, any causal perception shows the old state for its reaction time (one frame to the
camera, the NPU's latency, the arbiter's confirmation frames: about 0.3 s here). The frames within
:data:`REACTION_ALLOWANCE_S` of the truth last allowing the shown state are therefore counted
apart, as ``lag_frames``; ``false_go_frames`` are the others, the misreads and wrong holds that
make a stopping car go. ``strict_false_go_frames`` is the plain per-frame count (both together).

**The green-start delay** is, for each change of the truth from RED or RED_YELLOW to GREEN while
the stop line is scored, the time until the shown state is GREEN [s]. A change that ends (the
truth leaves GREEN, the governing line changes, the episode ends) before GREEN is shown is
counted as ``green_onsets_missed``; so is one still pending when the summary is taken.

**Where a false go comes from** (:func:`false_go_cause`):

- ``arbiter``: this frame's raw selection was not a go state; the arbiter held an earlier one;
- ``recognizer``: the detection taken lies on a governing head, and reads its state wrong;
- ``selector``: the detection taken lies on another head (a neighbouring arrow, a cross street's);
- ``ghost``: the detection taken lies on no mapped head (a false positive).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Sequence

import numpy as np

from tlsim.signals import SignalState

S = SignalState
#: Frames this soon [s] after the truth last allowed the shown go state are reaction lag, not misreads.
REACTION_ALLOWANCE_S = 0.5
#: A detection's centre within this many pixels of a head's true projection (or inside its box
#: height) is taken to show that head.
ATTRIBUTION_MIN_PX = 6.0
CAUSES = ("recognizer", "selector", "arbiter", "ghost")
_ALLOWS = {
    S.GREEN: (S.GREEN,),
    S.YELLOW: (S.GREEN, S.YELLOW),
}


def is_false_go(truth: Optional[SignalState], shown: SignalState) -> bool:
    """Whether showing ``shown`` lets a car go that ``truth`` stops (the strict, per-frame rule)."""
    if truth is None:
        return False
    if truth.stops_traffic:
        return shown in (S.GREEN, S.YELLOW)
    return truth == S.YELLOW and shown == S.GREEN


def false_go_cause(out, camera, true_pose, heads: Sequence, others: Sequence) -> tuple[str, Optional[str]]:
    """``(cause, head id)`` of a false-go frame (see the module docstring); the head is None for ``arbiter``/``ghost``.

    Args:
        out: the frame's :class:`~tlsim.selector.ego_lane.SelectorOutput`.
        camera: the shared camera model.
        true_pose: the ego's true pose (the attribution uses the truth, not the estimate).
        heads: the governing heads; others: the other mapped heads nearby.
    """
    chosen = out.chosen
    if chosen is None or out.raw_state not in (S.GREEN, S.YELLOW):
        return "arbiter", None
    governing = {h.id for h in heads}
    every = list(heads) + [h for h in others if h.id not in governing]
    if not every:
        return "ghost", None
    uv, depth, front = camera.project(np.array([h.position for h in every], dtype=float), true_pose)
    cu, cv = chosen.center
    tol = max(ATTRIBUTION_MIN_PX, chosen.box[3] - chosen.box[1])
    best, best_d = None, math.inf
    for head, p, ok in zip(every, uv, front):
        if not ok:
            continue
        d = math.hypot(p[0] - cu, p[1] - cv)
        if d < best_d:
            best, best_d = head, d
    if best is None or best_d > tol:
        return "ghost", None
    return ("recognizer" if best.id in governing else "selector"), best.id


@dataclass
class FalseGoEvent:
    """One run of consecutive false-go frames (outside the reaction allowance)."""

    t_start_s: float
    t_end_s: float
    frames: int
    true_state: str
    shown_state: str
    distance_min_m: Optional[float]
    distance_max_m: Optional[float]
    causes: dict = field(default_factory=dict)
    heads: list = field(default_factory=list)

    def as_dict(self) -> dict:
        r3 = lambda v: None if v is None else round(float(v), 3)  # noqa: E731
        return {
            "t_start_s": r3(self.t_start_s),
            "t_end_s": r3(self.t_end_s),
            "frames": self.frames,
            "true_state": self.true_state,
            "shown_state": self.shown_state,
            "distance_min_m": r3(self.distance_min_m),
            "distance_max_m": r3(self.distance_max_m),
            "causes": dict(sorted(self.causes.items())),
            "heads": sorted(set(self.heads)),
        }


class GoStats:
    """Counts false-go frames and events, and the green-start delays, frame by frame.

    Feed every scored frame in time order with :meth:`update`; :meth:`summary` gives the figures.
    """

    def __init__(self, allowance_s: float = REACTION_ALLOWANCE_S) -> None:
        self.allowance_s = allowance_s
        self.false_go_frames = 0
        self.lag_frames = 0
        self.events: list[FalseGoEvent] = []
        self.delays_s: list[float] = []
        self.onsets = 0
        self.missed = 0
        self._last_allowed: dict = {}  # shown go state -> last time the truth allowed it [s]
        self._open: Optional[FalseGoEvent] = None
        self._prev: Optional[tuple] = None  # (truth, line key) of the last scored frame
        self._onset_t: Optional[float] = None

    def update(
        self,
        t_s: float,
        truth: SignalState,
        shown: SignalState,
        distance_m: Optional[float] = None,
        cause: Optional[tuple[str, Optional[str]]] = None,
        line: Optional[str] = None,
    ) -> bool:
        """Count one scored frame; returns whether it is a false go (outside the allowance).

        Args:
            t_s: frame time [s]; truth, shown: the true and the shown ego-lane state.
            distance_m: distance to the stop line [m].
            cause: :func:`false_go_cause` of the frame, when it is a strict false go.
            line: the governing stop line's key; a change ends a pending green onset.
        """
        for go, allowed_by in _ALLOWS.items():
            if truth in allowed_by:
                self._last_allowed[go] = t_s
        self._green_onset(t_s, truth, shown, line)
        if not is_false_go(truth, shown):
            self._close()
            return False
        last = self._last_allowed.get(shown)
        if last is not None and t_s - last <= self.allowance_s + 1e-9:
            self.lag_frames += 1
            self._close()
            return False
        self.false_go_frames += 1
        ev = self._open
        if ev is None or ev.true_state != truth.name or ev.shown_state != shown.name:
            self._close()
            ev = self._open = FalseGoEvent(t_s, t_s, 0, truth.name, shown.name, distance_m, distance_m)
            self.events.append(ev)
        ev.t_end_s, ev.frames = t_s, ev.frames + 1
        if distance_m is not None:
            ev.distance_min_m = distance_m if ev.distance_min_m is None else min(ev.distance_min_m, distance_m)
            ev.distance_max_m = distance_m if ev.distance_max_m is None else max(ev.distance_max_m, distance_m)
        if cause is not None:
            ev.causes[cause[0]] = ev.causes.get(cause[0], 0) + 1
            if cause[1] is not None:
                ev.heads.append(cause[1])
        return True

    def gap(self, t_s: Optional[float] = None, truth: Optional[SignalState] = None) -> None:
        """An unscored frame (no line ahead, or out of range): ends a false-go run and a pending onset.

        With its time and true state (a line ahead, beyond the scored range), the truth still
        counts for the reaction allowance: a change just outside the range allows the frames just
        inside it as it would anywhere.
        """
        if t_s is not None and truth is not None:
            for go, allowed_by in _ALLOWS.items():
                if truth in allowed_by:
                    self._last_allowed[go] = t_s
        self._close()
        if self._onset_t is not None:
            self.missed += 1
        self._onset_t, self._prev = None, None

    def _close(self) -> None:
        self._open = None

    def _green_onset(self, t_s: float, truth: SignalState, shown: SignalState, line: Optional[str]) -> None:
        prev = self._prev
        if prev is not None and prev[1] != line and self._onset_t is not None:
            self.missed += 1
            self._onset_t = None
        if prev is not None and prev[1] == line and prev[0].stops_traffic and truth == S.GREEN:
            self.onsets += 1
            self._onset_t = t_s
        if self._onset_t is not None:
            if truth != S.GREEN:
                self.missed += 1
                self._onset_t = None
            elif shown == S.GREEN:
                self.delays_s.append(t_s - self._onset_t)
                self._onset_t = None
        self._prev = (truth, line)

    def summary(self) -> dict:
        d = sorted(self.delays_s)
        return {
            "false_go_frames": self.false_go_frames,
            "false_go_events": [e.as_dict() for e in self.events],
            "strict_false_go_frames": self.false_go_frames + self.lag_frames,
            "lag_frames": self.lag_frames,
            "reaction_allowance_s": self.allowance_s,
            "green_onsets": self.onsets,
            # An onset still pending when the summary is taken (the episode's end) is missed.
            "green_onsets_missed": self.missed + (self._onset_t is not None),
            "green_start_delays_s": [round(x, 3) for x in d],
            "green_start_delay_median_s": round(float(np.median(d)), 3) if d else None,
        }
