"""The reference stop-line planner on the ego-lane signal state.

- Car following: highway-env's IDM towards the lane's speed limit and the leader.
- RED / RED_YELLOW: a virtual standing obstacle so the bumper stops ``margin_m`` (1.5 m) before
  the line, with a kinematic floor: when the deceleration needed to stop there,
  ``v^2 / (2 (d - margin))``, exceeds 1 m/s^2 it is commanded (IDM alone brakes too gently at the
  end). The margin is a target, the line the limit: where holding the target would need more
  than ``b_comf`` and ``b_comf`` still stops the car before the line, it brakes at ``b_comf``. If
  even ``b_max`` cannot stop the car before the line, it goes (it is committed).
- YELLOW: the dilemma-zone decision at yellow onset, once per yellow: stop if
  ``d > v t_r + v^2 / (2 b)`` (it can stop comfortably before the line itself, ``d`` its
  distance), otherwise go. A car slower than a crawl (``CRAWL_MPS``) that has not crossed the line
  always stops: a standing car inside the margin can stop, whatever the rule's reaction term says
  (a YELLOW misread after red once sent a car standing 1.1 m before the line across on red).
  A go must also clear: when the observation knows the group's programmed yellow time
  (``yellow_s``) and the car, at its speed and acceleration (up to the limit), would reach the
  line only after that yellow less ``yellow_lag_s`` (how late perception may see the onset), it
  stops instead, braking up to ``b_max``, if that stops it before the line. A car that can
  neither stop comfortably nor clear in time is in the dilemma zone: a go there is a red
  crossing, a hard stop is not.
- UNKNOWN / OFF: conservative: treated as red (stop while ``b_max`` can still stop the car before
  the line); it keeps waiting at the line until a colour is known.
- GREEN: go.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from tlsim.ego.idm import can_stop
from tlsim.planning.idm import HighwayEnvIdm
from tlsim.planning.interface import Observation
from tlsim.signals import SignalState

#: Slower than this [m/s] a car before the line can always stop (it needs under 0.1 m at b_comf).
CRAWL_MPS = 1.0
#: Travel [s] at the current speed the floor allows for before its braking acts (a step is 1/15 s).
STEP_ALLOWANCE_S = 0.1


@dataclass(frozen=True)
class StopLineParams:
    """Decision parameters.

    Attributes:
        t_reaction_s: reaction time of the yellow rule [s].
        b_comf_mps2, b_max_mps2: comfortable and maximum deceleration [m/s^2].
        margin_m: where the bumper stops before the line [m].
        yellow_lag_s: how much later than the true onset perception may first show a yellow [s]
            (the time a go must clear the line in is the programmed yellow less this).
        obey_signals: ``False`` ignores the lights (a baseline that runs reds).
    """

    t_reaction_s: float = 1.0
    b_comf_mps2: float = 3.0
    b_max_mps2: float = 6.0
    margin_m: float = 1.5
    yellow_lag_s: float = 0.4
    obey_signals: bool = True


class StopLinePlanner:
    """Rule-based planner (see the module docstring)."""

    def __init__(
        self,
        params: StopLineParams = StopLineParams(),
        name: str = "stop_line",
        wants_ground_truth: bool = False,
        ego_length_m: float = 4.6,
    ) -> None:
        self.params = params
        self.name = name
        self.wants_ground_truth = wants_ground_truth
        self.idm = HighwayEnvIdm(ego_length_m)
        self._yellow_decision: Optional[bool] = None

    def reset(self) -> None:
        self._yellow_decision = None

    def act(self, obs: Observation) -> float:
        p = self.params
        v = obs.speed_mps
        acc = self.idm.accel(v, obs.speed_limit_mps, obs.leader_gap_m, obs.leader_speed_mps or 0.0)
        state = obs.signal_state
        if state != SignalState.YELLOW:
            self._yellow_decision = None
        if not p.obey_signals or obs.stop_distance_m is None:
            return acc
        d = obs.stop_distance_m - p.margin_m
        # Committed only when even b_max cannot stop the car before the line itself (not before
        # the margin: a slow car a little inside the margin can still stop, and must).
        can_still_stop = obs.stop_distance_m > -0.5 and v * v / (2.0 * p.b_max_mps2) <= obs.stop_distance_m + 0.5
        stop = False
        if state in (SignalState.RED, SignalState.RED_YELLOW, SignalState.UNKNOWN, SignalState.OFF):
            stop = can_still_stop
        elif state == SignalState.YELLOW:
            if self._yellow_decision is None:
                self._yellow_decision = self._stops_at_yellow(obs, can_still_stop)
            stop = self._yellow_decision
        if stop and obs.stop_distance_m > -0.5:
            acc = min(acc, self.idm.stop_at(v, obs.speed_limit_mps, max(obs.stop_distance_m, 0.0), p.margin_m))
            floor = self._floor(v, d, obs.stop_distance_m)
            if floor is not None:
                acc = min(acc, -floor)
        return acc

    def _floor(self, v: float, d: float, line_m: float) -> Optional[float]:
        """The kinematic floor's braking [m/s^2] at ``v`` [m/s], ``d`` [m] before the stopping
        point and ``line_m`` [m] before the line; ``None`` where the floor does not act (the stop
        needs under 1 m/s^2 and is more than 0.3 m away: the IDM's own approach is gentle enough).

        The margin is a target and the line the limit: where holding the target would brake
        harder than ``b_comf`` and ``b_comf`` still stops the car before the line (with
        ``STEP_ALLOWANCE_S`` of travel at ``v``), it brakes at ``b_comf``. At 15 Hz the floor
        reaches the stopping point still crawling (each step moves the car before the new
        deceleration acts), where holding the target meant one step of hard braking.
        """
        p = self.params
        need = v * v / (2.0 * d) if d > 0.05 else p.b_max_mps2
        if need <= 1.0 and d >= 0.3:
            return None
        if need > p.b_comf_mps2 and v * v / (2.0 * p.b_comf_mps2) + v * STEP_ALLOWANCE_S <= line_m:
            return p.b_comf_mps2
        return need

    def _stops_at_yellow(self, obs: Observation, can_still_stop: bool) -> bool:
        """The decision at a yellow's first observation: ``True`` to stop, ``False`` to go."""
        p, v, d = self.params, obs.speed_mps, obs.stop_distance_m
        if can_stop(d, v, p.t_reaction_s, p.b_comf_mps2) or (v < CRAWL_MPS and d > -0.5):
            return True
        if obs.yellow_s is None or not can_still_stop or d <= 0.0:
            return False
        # A go that reaches the line after the yellow has ended crosses on red.
        reach_s = time_to_reach(d, v, max(obs.accel_mps2, 0.0), max(obs.speed_limit_mps, v))
        return reach_s > obs.yellow_s - p.yellow_lag_s


def time_to_reach(d_m: float, v_mps: float, a_mps2: float, v_max_mps: float) -> float:
    """Time [s] to cover ``d_m`` [m] from ``v_mps`` [m/s], accelerating at ``a_mps2`` [m/s^2]
    (>= 0) up to ``v_max_mps`` [m/s], then at that speed."""
    if a_mps2 <= 1e-6 or v_mps >= v_max_mps:
        return d_m / max(v_mps, 1e-3)
    t1 = (v_max_mps - v_mps) / a_mps2
    d1 = v_mps * t1 + 0.5 * a_mps2 * t1 * t1
    if d1 >= d_m:
        return (math.sqrt(v_mps * v_mps + 2.0 * a_mps2 * d_m) - v_mps) / a_mps2
    return t1 + (d_m - d1) / v_max_mps
