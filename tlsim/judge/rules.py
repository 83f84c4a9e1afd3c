"""The judge's rules as code: one :class:`Judge` per episode, fed one sample per step.

The rules themselves, with their thresholds, are the docstring of :mod:`tlsim.judge`; distances
are [m], times [s], speeds [m/s], accelerations [m/s^2].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Optional

import numpy as np

from tlsim.ego.idm import can_stop
from tlsim.hdmap.map import HDMap, lane_position
from tlsim.hdmap.model import Link, NextStop
from tlsim.judge.geometry import LaneLocator, StopLineTable
from tlsim.judge.margins import MarginTracker
from tlsim.judge.schema import Event, EventKind, JudgeConfig, JudgeError, JudgeSample
from tlsim.signals import SignalState

# Lower = more restrictive. UNKNOWN sits above OFF: a state we cannot read may still be a red.
_RESTRICTIVENESS = {
    SignalState.RED: 0,
    SignalState.RED_YELLOW: 1,
    SignalState.YELLOW: 2,
    SignalState.UNKNOWN: 3,
    SignalState.OFF: 4,
    SignalState.GREEN: 5,
}


@dataclass
class _Pass:
    """What the judge remembers about one pass over one approach (keyed by the approach edge)."""

    crossed: bool = False
    stopped_correctly: bool = False
    false_stop: bool = False
    last_state: Optional[SignalState] = None
    yellow_onset: Optional[tuple[float, float, float, bool]] = None  # (t_s, d_m, v_mps, observed at onset)
    green_since_s: Optional[float] = None


@dataclass(frozen=True)
class _Movement:
    state: SignalState
    link: Optional[Link]
    how: str  # "lane", "approach" (lane change around the signal), "own", "unsignalized", "none"
    next_edge: str


class Judge:
    """Scores one episode from ground-truth samples (rules in :mod:`tlsim.judge`).

    Args:
        hdmap: the scene's HD map.
        config: thresholds and score weights.

    Usage::

        judge = Judge(hdmap)
        for each step: judge.update(JudgeSample(...))
        report = judge.summary()
    """

    def __init__(self, hdmap: HDMap, config: JudgeConfig = JudgeConfig()) -> None:
        self.map = hdmap
        self.config = config
        self._lines = StopLineTable(hdmap)
        self._locator: Optional[LaneLocator] = None  # built on first need: most loops always know the lane
        self._margins = MarginTracker(config.b_max_mps2)
        self.reset()

    # ------------------------------------------------------------------ public API
    def reset(self) -> None:
        """Forget everything: call between episodes."""
        self._events: list[Event] = []
        self._passes: dict[str, _Pass] = {}
        self._prev: Optional[JudgeSample] = None
        self._route: tuple[str, ...] = ()
        self._cursor = 0
        self._braking = False
        self._in_contact = False
        self._completion = 0.0
        self._dt = 0.0
        self._margins.reset()

    @property
    def events(self) -> list[Event]:
        """All events so far, in time order."""
        return list(self._events)

    def count(self, kind: EventKind) -> int:
        """Number of events of ``kind`` so far."""
        return sum(1 for e in self._events if e.kind == kind)

    @property
    def route_completion(self) -> float:
        """Fraction of the route driven, 0..1, from the latest sample."""
        return self._completion

    def score(self) -> float:
        """The driving score: completion times a penalty factor per infraction."""
        c = self.config
        return (
            self._completion
            * c.red_penalty ** self.count("red_violation")
            * c.amber_penalty ** self.count("amber_violation")
            * c.collision_penalty ** self.count("collision")
            * c.false_stop_penalty ** self.count("false_stop")
        )

    def summary(self) -> dict:
        """The judge's part of ``report.json``."""
        return {
            "score": self.score(),
            "red_violations": self.count("red_violation"),
            "amber_violations": self.count("amber_violation"),
            "stopped_correctly": self.count("stopped_correctly"),
            "false_stops": self.count("false_stop"),
            "collisions": self.count("collision"),
            "hard_brakes": self.count("hard_brake"),
            "route_completion": self._completion,
            "margins": self._margins.summary(),
            "events": [e.to_dict() for e in self._events],
        }

    def update(self, sample: JudgeSample) -> list[Event]:
        """Judge one step; returns the events of this step.

        Raises:
            JudgeError: a non-finite pose or time, or time running backwards (no :meth:`reset`).
        """
        self._check(sample)
        self._advance_route(sample)
        self._dt = sample.t_s - self._prev.t_s if self._prev is not None else 0.0
        new: list[Event] = []
        if self._prev is not None:
            new.extend(self._judge_crossings(self._prev, sample))
        ahead_edge = self._judge_approach(sample, new)
        self._end_passes(sample, ahead_edge)
        new.extend(self._judge_comfort_and_contact(sample))
        length = sample.route_length_m
        self._completion = float(np.clip(sample.route_progress_m / length, 0.0, 1.0)) if length > 0 else 0.0
        self._prev = sample
        self._events.extend(new)
        return new

    # ------------------------------------------------------------------ input handling
    def _check(self, s: JudgeSample) -> None:
        for name in ("t_s", "x_m", "y_m", "yaw_rad", "speed_mps", "accel_mps2"):
            if not math.isfinite(getattr(s, name)):
                raise JudgeError(
                    f"judge sample at t={s.t_s}: {name} = {getattr(s, name)!r} is not finite",
                    "feed the judge the ego's true state",
                )
        if self._prev is not None and s.t_s < self._prev.t_s:
            raise JudgeError(
                f"judge sample time went backwards ({s.t_s} s after {self._prev.t_s} s)",
                "call Judge.reset() between episodes",
            )

    def _advance_route(self, s: JudgeSample) -> None:
        """Track where on the route the ego is, so a route through the same edge twice reads right."""
        route = tuple(s.route)
        if route != self._route:
            self._route, self._cursor = route, 0
        lane = self.map.lanes.get(s.lane_id)
        if lane is None or lane.internal:
            return
        for start in (self._cursor, 0):  # from 0 again: the ego was put back on the route (a respawn)
            try:
                self._cursor = route.index(lane.edge_id, start)
                return
            except ValueError:
                continue

    def _next_route_edge(self, edge_id: str) -> str:
        """The route edge after ``edge_id`` ('' when ``edge_id`` is last or not on the route)."""
        hits = [i for i, e in enumerate(self._route) if e == edge_id]
        if not hits:
            return ""
        # the most recent visit of that edge; the crossing just happened, so it is not in the future
        before = [i for i in hits if i <= self._cursor]
        i = before[-1] if before else hits[0]
        return self._route[i + 1] if i + 1 < len(self._route) else ""

    def _locate(self, s: JudgeSample) -> Optional[tuple[str, float]]:
        lane = self.map.lanes.get(s.lane_id)
        if lane is not None:
            return s.lane_id, lane_position(lane, s.x_m, s.y_m)[0]
        if self._locator is None:
            self._locator = LaneLocator(self.map)
        return self._locator.locate(s.x_m, s.y_m, s.yaw_rad)

    # ------------------------------------------------------------------ signal states
    def _edge(self, lane_id: str) -> str:
        lane = self.map.lanes.get(lane_id)
        return lane.edge_id if lane is not None else ""

    @staticmethod
    def _link_state(link: Link, tls_states: Mapping[str, str]) -> SignalState:
        state = tls_states.get(link.tls_id)
        if state is None or link.index >= len(state):
            return SignalState.UNKNOWN
        return SignalState.from_sumo(state[link.index])

    def _movement(self, lane_id: str, next_edge: str, tls_states: Mapping[str, str]) -> _Movement:
        """The state of the connection from ``lane_id``'s approach to ``next_edge`` (see :mod:`tlsim.judge`)."""
        links: list[Link] = []
        how = "none"
        if next_edge:
            links = [l for l in self.map.signalized_links_from(lane_id) if self._edge(l.to_lane) == next_edge]
            how = "lane"
            if not links:
                if any(self._edge(to) == next_edge and not tls for to, _via, _d, tls in self.map.outgoing(lane_id)):
                    return _Movement(SignalState.OFF, None, "unsignalized", next_edge)
                links = [
                    l
                    for other in self.map.lanes_of_edge(self._edge(lane_id))
                    for l in self.map.signalized_links_from(other)
                    if self._edge(l.to_lane) == next_edge
                ]
                how = "approach"
        if not links:
            links = self.map.signalized_links_from(lane_id)
            how = "own"
        if not links:
            return _Movement(SignalState.UNKNOWN, None, "none", next_edge)
        states = [self._link_state(l, tls_states) for l in links]
        k = min(range(len(links)), key=lambda j: (_RESTRICTIVENESS[states[j]], links[j].index))
        return _Movement(states[k], links[k], how, next_edge)

    # ------------------------------------------------------------------ crossings
    def _judge_crossings(self, prev: JudgeSample, cur: JudgeSample) -> list[Event]:
        p0 = np.array([prev.x_m, prev.y_m])
        p1 = np.array([cur.x_m, cur.y_m])
        if float(np.hypot(*(p1 - p0))) > self.config.max_jump_m:
            return []
        out: list[Event] = []
        for i, frac, q in self._lines.crossings(p0, p1, self.config.lateral_margin_m):
            lane_id, edge = self._lines.lane_ids[i], self._lines.edge_ids[i]
            p = self._passes.setdefault(edge, _Pass())
            if p.crossed:
                continue  # once per pass: wiggling over the line, or a second lane's line in the same move
            p.crossed = True
            next_edge = self._next_route_edge(edge)
            before = self._movement(lane_id, next_edge, prev.tls_states)
            after = self._movement(lane_id, next_edge, cur.tls_states)
            m = max(before, after, key=lambda mv: _RESTRICTIVENESS[mv.state])
            t = prev.t_s + frac * (cur.t_s - prev.t_s)
            v = prev.speed_mps + frac * (cur.speed_mps - prev.speed_mps)
            out.append(self._crossing_event(t, q, lane_id, m, p, v))
        return out

    def _crossing_event(self, t: float, q: np.ndarray, lane_id: str, m: _Movement, p: _Pass, v_mps: float) -> Event:
        c = self.config
        where = f"crossed {lane_id}'s stop line towards {m.next_edge or '(route ends)'}"
        if m.how == "approach":
            where += (
                f" (lane {lane_id} has no link there: judged by the approach's links, lane change around the signal)"
            )
        elif m.how == "own":
            where += " (route does not continue here: judged by the lane's own links)"
        if m.state.stops_traffic:
            kind, detail = "red_violation", f"{where} on {m.state.name}"
            self._margins.red_crossing(v_mps)
        elif m.state == SignalState.YELLOW:
            onset = p.yellow_onset
            if onset is None:
                kind, detail = "crossed", f"{where} on YELLOW; yellow onset not observed"
            else:
                t_on, d_on, v_on, observed = onset
                bound = v_on * c.t_reaction_s + v_on**2 / (2.0 * c.b_comf_mps2)
                self._margins.yellow_crossing(bound, d_on)
                numbers = (
                    f"at yellow {'onset' if observed else 'first seen'} t={t_on:.2f} s: "
                    f"d={d_on:.1f} m, v={v_on:.1f} m/s, v*t_r+v^2/2b={bound:.1f} m"
                )
                if can_stop(d_on, v_on, c.t_reaction_s, c.b_comf_mps2):
                    kind, detail = "amber_violation", f"{where} on YELLOW; could have stopped {numbers}"
                else:
                    kind, detail = "crossed", f"{where} on YELLOW inside the dilemma zone {numbers}"
        else:
            kind, detail = "crossed", f"{where} on {m.state.name}"
        return Event(
            t,
            kind,
            float(q[0]),
            float(q[1]),
            m.link.tls_id if m.link else "",
            m.link.index if m.link else -1,
            m.state.name,
            detail,
            lane_id,
        )

    # ------------------------------------------------------------------ the approach ahead
    def _judge_approach(self, s: JudgeSample, out: list[Event]) -> Optional[str]:
        """Amber onset, correct stops and false stops at the stop line ahead; returns its edge."""
        located = self._locate(s)
        if located is None:
            return None
        lane_id, pos_m = located
        ns = self.map.next_stop(lane_id, pos_m, self._route[self._cursor :])
        if ns is None:
            return None
        edge = self._edge(ns.lane_id)
        on_approach = self._edge(lane_id) == edge
        if on_approach:
            # SUMO may still report the approach lane with the bumper just over the line
            i = self._lines.index_of.get(ns.lane_id, -1)
            if i >= 0 and self._lines.signed_distance(i, s.x_m, s.y_m) > 0.0:
                return edge
        p = self._passes.setdefault(edge, _Pass())
        if p.crossed:
            return edge  # back behind a line already crossed (a wiggle): judged once, at the crossing
        m = self._movement(lane_id if on_approach else ns.lane_id, self._edge(ns.link.to_lane), s.tls_states)
        self._track_phase(p, m.state, s.t_s, ns.distance_m, s.speed_mps)
        self._track_margins(s, m.state, ns.distance_m)
        for event in (self._correct_stop(s, p, m, ns), self._false_stop(s, p, m, ns)):
            if event is not None:
                out.append(event)
        return edge

    def _track_margins(self, s: JudgeSample, state: SignalState, d_m: float) -> None:
        """The red margin and the dilemma-zone time at the line ahead, ``d_m`` [m] away."""
        c = self.config
        if state.stops_traffic:
            self._margins.at_red(d_m, s.speed_mps)
        elif (
            state == SignalState.YELLOW and d_m > 0.0 and not can_stop(d_m, s.speed_mps, c.t_reaction_s, c.b_comf_mps2)
        ):
            self._margins.dilemma_zone_s += self._dt

    @staticmethod
    def _track_phase(p: _Pass, state: SignalState, t_s: float, d_m: float, v_mps: float) -> None:
        """Remember the yellow onset (``t_s`` [s], distance ``d_m`` [m] to the line, speed ``v_mps``
        [m/s]) and since when the light is green: a crossing on yellow and a false stop are judged by them."""
        if state == SignalState.YELLOW and p.last_state != SignalState.YELLOW:
            p.yellow_onset = (t_s, d_m, v_mps, p.last_state is not None)
        elif state == SignalState.GREEN:
            p.yellow_onset = None  # a new cycle: the next yellow has its own onset
            if p.last_state != SignalState.GREEN:
                p.green_since_s = t_s
        p.last_state = state

    def _correct_stop(self, s: JudgeSample, p: _Pass, m: _Movement, ns: NextStop) -> Optional[Event]:
        """The pass's first stop at a red: within the stop window of the line, or queued behind a stopped leader."""
        c = self.config
        d = ns.distance_m
        if not (m.state.stops_traffic and not p.stopped_correctly and s.speed_mps < c.stop_speed_mps):
            return None
        queued = (
            s.leader_gap_m is not None
            and s.leader_gap_m <= c.queue_gap_m
            and d <= c.queue_range_m
            and (s.leader_speed_mps or 0.0) < c.queue_leader_speed_mps
        )
        if not (0.0 <= d <= c.stop_window_m or queued):
            return None
        p.stopped_correctly = True
        why = (
            f"stopped {d:.1f} m before the line"
            if d <= c.stop_window_m
            else f"queued {s.leader_gap_m:.1f} m behind a stopped leader, {d:.1f} m before the line"
        )
        tls_id, index = (m.link.tls_id, m.link.index) if m.link else ("", -1)
        return Event(
            s.t_s,
            "stopped_correctly",
            s.x_m,
            s.y_m,
            tls_id,
            index,
            m.state.name,
            f"{why} of {ns.lane_id} on {m.state.name}",
            ns.lane_id,
        )

    def _false_stop(self, s: JudgeSample, p: _Pass, m: _Movement, ns: NextStop) -> Optional[Event]:
        """The pass's first near-halt before a line green for the grace time, with no leader close ahead."""
        c = self.config
        d = ns.distance_m
        slow_at_green = (
            m.state == SignalState.GREEN
            and s.speed_mps < c.false_stop_speed_mps
            and 0.0 <= d <= c.false_stop_range_m
            and not (s.leader_gap_m is not None and s.leader_gap_m <= c.false_stop_leader_m)
            and p.green_since_s is not None
        )
        if slow_at_green:
            self._margins.slow_on_green(c.false_stop_grace_s, s.t_s - p.green_since_s)
        if not (slow_at_green and not p.false_stop and s.t_s - p.green_since_s >= c.false_stop_grace_s):
            return None
        p.false_stop = True
        tls_id, index = (m.link.tls_id, m.link.index) if m.link else ("", -1)
        return Event(
            s.t_s,
            "false_stop",
            s.x_m,
            s.y_m,
            tls_id,
            index,
            m.state.name,
            f"{s.speed_mps:.1f} m/s {d:.1f} m before {ns.lane_id}'s GREEN line, "
            f"green for {s.t_s - p.green_since_s:.1f} s, no leader within {c.false_stop_leader_m:.0f} m",
            ns.lane_id,
        )

    def _end_passes(self, s: JudgeSample, ahead_edge: Optional[str]) -> None:
        """End passes the ego has left, so a later visit of the same approach is judged afresh."""
        here = np.array([s.x_m, s.y_m])
        for edge in list(self._passes):
            p = self._passes[edge]
            if edge == ahead_edge and not p.crossed:
                continue
            if not p.crossed and ahead_edge is None:
                continue  # the lane is momentarily unknown: keep the approach's memory
            mids = self._lines.mid_by_edge.get(edge)
            far = mids is None or float(np.min(np.hypot(*(mids - here).T))) > self.config.pass_reset_m
            if far:
                del self._passes[edge]

    # ------------------------------------------------------------------ comfort and contact
    def _judge_comfort_and_contact(self, s: JudgeSample) -> list[Event]:
        c = self.config
        out: list[Event] = []
        if not self._braking and s.accel_mps2 < -c.hard_brake_mps2:
            self._braking = True
            out.append(
                Event(
                    s.t_s,
                    "hard_brake",
                    s.x_m,
                    s.y_m,
                    detail=f"a={s.accel_mps2:.1f} m/s^2 < -{c.hard_brake_mps2:.1f} m/s^2 at {s.speed_mps:.1f} m/s",
                )
            )
        elif self._braking and s.accel_mps2 > -(c.hard_brake_mps2 - c.hard_brake_hysteresis_mps2):
            self._braking = False
        self._margins.leader_gap(s.leader_gap_m, bool(s.collision))
        overlap = c.leader_overlap_is_collision and s.leader_gap_m is not None and s.leader_gap_m < 0.0
        contact = bool(s.collision) or overlap
        if contact and not self._in_contact:
            why = (
                "SUMO reported a collision"
                if s.collision
                else f"footprint overlap with the leader (gap {s.leader_gap_m:.2f} m)"
            )
            out.append(Event(s.t_s, "collision", s.x_m, s.y_m, detail=f"{why} at {s.speed_mps:.1f} m/s"))
        self._in_contact = contact
        return out
