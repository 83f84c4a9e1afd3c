"""Continuous safety margins: how close an episode came to each violation the judge counts.

The judge's counts are integers; a search over scenario parameters (:mod:`tlsim.search`) needs a
number that moves smoothly towards a violation, so that it can climb towards one. Each margin is
taken at the episode's worst moment (its minimum) and is ``None`` when the episode never met the
situation. A violation is a margin below 0 (for the two marked ``<= 0``, at or below 0):

``red_margin_m``
    While the movement ahead is RED or RED_YELLOW and the ego has not crossed its line: the
    distance to the line minus the distance needed to stop at ``b_max_mps2``,
    ``d - v^2 / (2 b_max)``, floored at 0 (a light that turns green before the ego arrives excuses
    a stop it could no longer make). At a crossing on red: ``-v^2 / (2 b_max)``, the stop it
    lacked, with ``v`` the speed at the crossing. Negative exactly when a red violation was counted.
``amber_margin_m``
    At each crossing on YELLOW with an observed onset: ``v t_r + v^2/(2 b_comf) - d`` at the onset,
    i.e. how far inside the dilemma zone the ego was. Negative exactly when an amber violation was
    counted (it could have stopped by that many metres).
``false_stop_margin_s`` (``<= 0``)
    While the ego is slower than ``false_stop_speed_mps`` within ``false_stop_range_m`` of a GREEN
    line with no leader close ahead: ``false_stop_grace_s`` minus the time the light has been green.
    At or below 0 exactly when a false stop was counted.
``gap_margin_m`` (``<= 0``)
    The smallest bumper-to-bumper gap to the vehicle ahead [m]; 0 or less on a collision (an
    overlap, or SUMO's collision report, which sets it to at most 0).

``false_go_margin_s``
    From the selector, not the judge (:func:`episode_margins`): minus the longest false-go event
    [s] (:mod:`tlsim.selector.falsego`); ``None`` without one.

``dilemma_zone_s`` is an exposure, not a margin: the time spent, while the light ahead was YELLOW,
closer to the line than the comfortable stopping distance (``can_stop`` false) and not past it.
"""

from __future__ import annotations

import math
from typing import Optional

#: The margins :class:`MarginTracker` reports, and whether a violation is ``< 0`` or ``<= 0``.
MARGINS = {
    "red_margin_m": "<0",
    "amber_margin_m": "<0",
    "false_stop_margin_s": "<=0",
    "gap_margin_m": "<=0",
    "false_go_margin_s": "<0",
}


def is_violation(name: str, value: Optional[float]) -> bool:
    """Does margin ``name`` at ``value`` mean the violation happened?"""
    if value is None:
        return False
    return value < 0 if MARGINS[name] == "<0" else value <= 0


class MarginTracker:
    """The running minimum of each margin over one episode (see the module docstring).

    Args:
        b_max_mps2: the hardest deceleration the ego can brake at [m/s^2] (the red margin's).
    """

    def __init__(self, b_max_mps2: float) -> None:
        self.b_max_mps2 = b_max_mps2
        self.reset()

    def reset(self) -> None:
        self._min: dict[str, Optional[float]] = dict.fromkeys(k for k in MARGINS if k != "false_go_margin_s")
        self.dilemma_zone_s = 0.0

    def _take(self, name: str, value: float) -> None:
        if math.isfinite(value):
            old = self._min[name]
            self._min[name] = value if old is None else min(old, value)

    def at_red(self, distance_m: float, speed_mps: float) -> None:
        """A step before the line with the movement ahead at RED/RED_YELLOW."""
        self._take("red_margin_m", max(0.0, distance_m - speed_mps**2 / (2.0 * self.b_max_mps2)))

    def red_crossing(self, speed_mps: float) -> None:
        """A crossing on red at ``speed_mps`` (a red violation)."""
        self._take("red_margin_m", -(max(speed_mps, 1e-3) ** 2) / (2.0 * self.b_max_mps2))

    def yellow_crossing(self, bound_m: float, onset_distance_m: float) -> None:
        """A crossing on yellow: the comfortable stopping distance and the distance at the onset [m]."""
        self._take("amber_margin_m", bound_m - onset_distance_m)

    def slow_on_green(self, grace_s: float, green_for_s: float) -> None:
        """A step meeting the false-stop conditions except the grace time."""
        self._take("false_stop_margin_s", grace_s - green_for_s)

    def leader_gap(self, gap_m: Optional[float], collision: bool) -> None:
        """The step's bumper gap to the leader [m] (``None``: no leader), and SUMO's collision flag."""
        if gap_m is not None:
            self._take("gap_margin_m", gap_m)
        if collision:
            self._take("gap_margin_m", min(0.0, gap_m if gap_m is not None else 0.0))

    def summary(self) -> dict:
        """``{margin: worst value or None}`` plus ``dilemma_zone_s``."""
        out = {k: (None if v is None else round(v, 4)) for k, v in self._min.items()}
        out["dilemma_zone_s"] = round(self.dilemma_zone_s, 4)
        return out


def episode_margins(judge_summary: dict, selector: dict, frame_s: float = 1.0 / 15.0) -> dict:
    """The judge's margins plus ``false_go_margin_s`` from the selector's false-go events.

    Args:
        judge_summary: :meth:`tlsim.judge.Judge.summary`.
        selector: the selector's summary (``false_go_events`` with ``t_start_s``, ``t_end_s``).
        frame_s: one frame [s]: an event's duration counts its last frame.
    """
    events = selector.get("false_go_events") or []
    longest = max((e["t_end_s"] - e["t_start_s"] + frame_s for e in events), default=None)
    return {**judge_summary["margins"], "false_go_margin_s": None if longest is None else -round(longest, 4)}
