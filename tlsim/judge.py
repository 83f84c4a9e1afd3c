"""The judge: did the ego stop correctly? Scored from ground truth only.

The loop feeds :meth:`Judge.update` one :class:`JudgeSample` per simulation step:
the ego's true front-bumper position, speed and acceleration, its SUMO lane and
route, the true SUMO state string of every traffic light, its leader, and
SUMO's collision report. The judge never sees perception output, so it scores
the *consequences* of the recognizer and the planner, not their outputs.

Terms
-----
*Stop line*: the line across the end of a signalized approach lane
(:attr:`tlsim.hdmap.HDMap.stop_lines`), a segment from ``right`` to ``left``.
*Approach*: all lanes of one edge that end at a junction; one junction pass of
the ego over an approach is one *pass*. Everything below is counted at most once
per pass, so a trajectory that wiggles back and forth over a line counts once.
A pass ends once the ego is more than ``pass_reset_m`` from the approach's stop
lines after crossing them (or after another approach has come ahead instead),
so a route that loops back through the same junction is judged again.

*Movement state*: the true state of the connection the ego takes over a stop
line. The connection is the link from the crossed lane to the route's next edge
after that lane's edge. If the crossed lane has no link to that edge (the ego
crossed the left-turn lane's line on its green arrow and then went straight),
the links from *any* lane of the approach edge to the next route edge are used
(the movement actually made) and the most restrictive state among them counts:
this is how going around a signal by changing lanes is caught. If the route does
not continue through that junction (or the lane's edge is not on the route), the
crossed lane's own links count, most restrictive first. An unsignalized
connection to the next edge has state OFF (nothing to violate). Restrictiveness:
RED > RED_YELLOW > YELLOW > UNKNOWN > OFF > GREEN.

Rules
-----
**Crossing.** The front bumper crosses a stop line when the straight segment
between two consecutive samples goes from on-or-before the line (signed distance
along the line's heading <= 0) to after it (> 0) and meets the line segment,
extended on each side by ``lateral_margin_m`` (about half a car width, so a car
whose body still overlaps the line counts). Every stop line of the map is tested,
not only the lane the ego reports, so changing lanes cannot hide a crossing. A
crossing needs a previous sample before the line: spawning past a line is no
crossing; so is a jump longer than ``max_jump_m`` between two samples (a
teleport, not driving). The movement state is read at both samples around the
crossing and the less restrictive one is used: the crossing happened somewhere
in between, and the ego gets the benefit of the doubt at one step's resolution.
Each crossing records exactly one event: ``red_violation``, ``amber_violation``
or ``crossed`` (a legal crossing, for the record).

**Red-light violation** (``red_violation``): a crossing while the movement state
is RED or RED_YELLOW. A light that turns red after the ego crossed is no
violation (the crossing was judged when it happened, and is never judged again
in that pass).

**Amber violation** (``amber_violation``): a crossing on YELLOW when the ego could
have stopped at yellow onset. While an approach is ahead, the judge remembers the
ego's distance ``d`` to its stop line and speed ``v`` at the step its movement
state turned YELLOW; the crossing is a violation if ``d > v*t_r + v^2/(2*b)``
(:func:`tlsim.ego.idm.can_stop`, ``t_r = t_reaction_s``, ``b = b_comf_mps2``).
Crossing on yellow inside the dilemma zone (``d`` at or below that bound) is a
legal crossing. If the light was already yellow when the approach first came
ahead, that first observation stands in for the onset: the true onset was
farther away, so this can only excuse, never convict, a driver at steady speed.
If no yellow was observed at all before the crossing, it is a legal crossing
marked "yellow onset not observed".

**Stopped correctly** (``stopped_correctly``): while the movement state of the
approach ahead (found with :meth:`HDMap.next_stop` from the ego's lane and
position, :func:`tlsim.hdmap.lane_position`) is RED or RED_YELLOW, the speed is
below ``stop_speed_mps`` and either the bumper is 0 to ``stop_window_m`` before
the line, or the ego is queued: a leader within ``queue_gap_m`` that is itself
below ``queue_leader_speed_mps`` (an unknown leader speed counts as stopped),
no farther than ``queue_range_m`` from the line. Counted once per pass, the first
step the condition holds, and only before the pass's crossing.

**False stop** (``false_stop``): speed below ``false_stop_speed_mps`` within
``false_stop_range_m`` before a stop line whose movement state is GREEN, with no
leader within ``false_stop_leader_m``. The state must have been green for at
least ``false_stop_grace_s`` as observed, so pulling away after red turns green
(reaction time plus getting up to speed) is not a false stop. Once per pass.

**Hard braking** (``hard_brake``): longitudinal acceleration below
``-hard_brake_mps2``. One event per braking episode: the episode ends when the
acceleration rises above ``-(hard_brake_mps2 - hard_brake_hysteresis_mps2)``.

**Collision** (``collision``): SUMO reported a collision involving the ego, or
(with ``leader_overlap_is_collision``) the bumper-to-bumper gap to the leader is
negative, i.e. the footprints overlap. One event per episode of contact.

**Route completion**: ``route_progress_m / route_length_m`` of the latest sample,
clipped to 0..1.

**Score** (in the style of the CARLA leaderboard's driving score)::

    score = completion * red_penalty**red * amber_penalty**amber
            * collision_penalty**collisions * false_stop_penalty**false_stops

with 0.7, 0.85, 0.6 and 0.95 by default. Hard brakes are reported, not scored.

Events carry the time and position of what happened: for a crossing, the point
on the bumper's path where it met the line and the interpolated time; otherwise
the sample's.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, Mapping, Optional

import numpy as np

from tlsim.ego.idm import can_stop
from tlsim.errors import ConfigError, TlsimError
from tlsim.hdmap.map import HDMap, lane_position
from tlsim.hdmap.model import Link
from tlsim.signals import SignalState

EventKind = Literal["red_violation", "amber_violation", "stopped_correctly", "false_stop", "collision",
                    "hard_brake", "crossed"]

# Lower = more restrictive. UNKNOWN sits above OFF: a state we cannot read may still be a red.
_RESTRICTIVENESS = {
    SignalState.RED: 0,
    SignalState.RED_YELLOW: 1,
    SignalState.YELLOW: 2,
    SignalState.UNKNOWN: 3,
    SignalState.OFF: 4,
    SignalState.GREEN: 5,
}


class JudgeError(TlsimError):
    """The judge was fed a sample it cannot score (non-finite pose, time running backwards)."""


@dataclass(frozen=True)
class JudgeSample:
    """Ground truth of one simulation step.

    Attributes:
        t_s: simulation time [s]; must not decrease within an episode.
        x_m, y_m: the ego's front bumper centre, network coordinates [m].
        yaw_rad: heading, counter-clockwise from +x [rad].
        speed_mps: speed [m/s].
        accel_mps2: longitudinal acceleration [m/s^2], negative when braking.
        lane_id: the SUMO lane the ego is on; may be internal (``:...``); ``''`` if unknown
            (the judge then finds the lane from the pose).
        route: the ego route's edge ids, in order.
        tls_states: SUMO state string per traffic light id, this step.
        leader_gap_m: bumper-to-bumper gap to the vehicle ahead [m] (SUMO's ``getLeader`` gap
            *plus* the ego's minGap); ``None`` when there is none within range.
        leader_speed_mps: the leader's speed [m/s], ``None`` if unknown.
        collision: SUMO reported a collision involving the ego this step.
        route_progress_m: distance driven along the route [m].
        route_length_m: the route's length [m].
    """

    t_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    accel_mps2: float
    lane_id: str
    route: tuple[str, ...]
    tls_states: Mapping[str, str]
    leader_gap_m: Optional[float] = None
    leader_speed_mps: Optional[float] = None
    collision: bool = False
    route_progress_m: float = 0.0
    route_length_m: float = 1.0


@dataclass(frozen=True)
class JudgeConfig:
    """Thresholds and score weights of the judge (see the module docstring for the rules).

    Attributes:
        t_reaction_s: reaction time of the amber rule [s].
        b_comf_mps2: comfortable deceleration of the amber rule [m/s^2].
        stop_speed_mps: below this the ego counts as stopped [m/s].
        stop_window_m: a correct stop has the bumper 0 to this far before the line [m].
        queue_gap_m: a stop behind a stopped leader this close counts as queued [m].
        queue_leader_speed_mps: the leader counts as stopped below this speed [m/s].
        queue_range_m: a queued stop counts up to this far before the line [m].
        false_stop_speed_mps: slower than this at green is a stop [m/s].
        false_stop_range_m: false stops count within this distance before a green line [m].
        false_stop_leader_m: a leader within this gap excuses a slow ego [m].
        false_stop_grace_s: the state must have been green this long first [s].
        hard_brake_mps2: deceleration above this is hard braking [m/s^2].
        hard_brake_hysteresis_mps2: an episode ends when the deceleration falls this far below
            ``hard_brake_mps2`` [m/s^2].
        lateral_margin_m: how far outside a stop line's segment a crossing still counts [m].
        max_jump_m: a longer move between two samples is a teleport, not a crossing [m].
        pass_reset_m: an approach's pass ends this far from its stop lines [m].
        leader_overlap_is_collision: a negative leader gap (footprint overlap) is a collision.
        red_penalty, amber_penalty, collision_penalty, false_stop_penalty: score factor per event.
    """

    t_reaction_s: float = 1.0
    b_comf_mps2: float = 3.0
    stop_speed_mps: float = 0.1
    stop_window_m: float = 5.0
    queue_gap_m: float = 8.0
    queue_leader_speed_mps: float = 0.5
    queue_range_m: float = 200.0
    false_stop_speed_mps: float = 2.0
    false_stop_range_m: float = 60.0
    false_stop_leader_m: float = 40.0
    false_stop_grace_s: float = 3.0
    hard_brake_mps2: float = 4.0
    hard_brake_hysteresis_mps2: float = 1.0
    lateral_margin_m: float = 1.0
    max_jump_m: float = 30.0
    pass_reset_m: float = 50.0
    leader_overlap_is_collision: bool = True
    red_penalty: float = 0.7
    amber_penalty: float = 0.85
    collision_penalty: float = 0.6
    false_stop_penalty: float = 0.95

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                continue
            if not math.isfinite(value) or value < 0.0:
                raise ConfigError(f"judge config: {f.name} = {value!r} must be a finite number >= 0",
                                  f"set {f.name} to a non-negative value")
            if f.name.endswith("_penalty") and not 0.0 < value <= 1.0:
                raise ConfigError(f"judge config: {f.name} = {value!r} must lie in (0, 1]",
                                  "a penalty is the factor the score is multiplied by per event")
        if self.hard_brake_hysteresis_mps2 > self.hard_brake_mps2:
            raise ConfigError("judge config: hard_brake_hysteresis_mps2 exceeds hard_brake_mps2",
                              "use a hysteresis smaller than the hard-braking threshold")
        if self.pass_reset_m <= self.stop_window_m:
            raise ConfigError("judge config: pass_reset_m must exceed stop_window_m",
                              "a pass must not end while the ego waits at its stop line")


@dataclass(frozen=True)
class Event:
    """One judged event.

    Attributes:
        t_s: when it happened [s] (a crossing: interpolated between the two samples).
        kind: ``red_violation``, ``amber_violation``, ``stopped_correctly``, ``false_stop``,
            ``collision``, ``hard_brake`` or ``crossed`` (a legal crossing, for the record).
        x_m, y_m: where [m] (a crossing: where the bumper met the line).
        tls_id, link_index: the traffic light link judged (``''`` and -1 when none).
        state: the signal state judged, by name (``''`` when none).
        detail: a human-readable reason with the numbers behind it.
        lane_id: the approach lane whose stop line it concerns (``''`` when none).
    """

    t_s: float
    kind: EventKind
    x_m: float
    y_m: float
    tls_id: str = ""
    link_index: int = -1
    state: str = ""
    detail: str = ""
    lane_id: str = ""

    def to_dict(self) -> dict:
        """Plain data for ``report.json``."""
        return dataclasses.asdict(self)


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


class _StopLineTable:
    """Every stop line as arrays, so one step tests all of them at once."""

    def __init__(self, hdmap: HDMap) -> None:
        lane_ids, mids, fwd, side, half = [], [], [], [], []
        for lane_id, sl in hdmap.stop_lines.items():
            left, right = np.asarray(sl.left, float), np.asarray(sl.right, float)
            across = left - right
            length = float(np.hypot(*across))
            if length < 1e-9:
                continue
            u = across / length  # right -> left
            f = np.array([u[1], -u[0]])  # u turned -90 deg: the direction of travel
            if f @ np.array([math.cos(sl.heading_rad), math.sin(sl.heading_rad)]) < 0:
                f = -f
            lane_ids.append(lane_id)
            mids.append((left + right) / 2.0)
            fwd.append(f)
            side.append(u)
            half.append(length / 2.0)
        self.lane_ids = lane_ids
        self.index_of = {lane_id: i for i, lane_id in enumerate(lane_ids)}
        self.edge_ids = [hdmap.lanes[l].edge_id for l in lane_ids]
        self.mid = np.array(mids, float).reshape(-1, 2)
        self.fwd = np.array(fwd, float).reshape(-1, 2)
        self.side = np.array(side, float).reshape(-1, 2)
        self.half = np.array(half, float)
        by_edge: dict[str, list[int]] = {}
        for i, edge in enumerate(self.edge_ids):
            by_edge.setdefault(edge, []).append(i)
        self.mid_by_edge: dict[str, np.ndarray] = {e: self.mid[idx] for e, idx in by_edge.items()}

    def signed_distance(self, i: int, x_m: float, y_m: float) -> float:
        """Distance of (x, y) past line ``i`` along its direction of travel [m] (negative = before)."""
        return float((np.array([x_m, y_m]) - self.mid[i]) @ self.fwd[i])

    def crossings(self, p0: np.ndarray, p1: np.ndarray, margin_m: float) -> list[tuple[int, float, np.ndarray]]:
        """Lines crossed by the bumper moving p0 -> p1: ``(line index, fraction of the move, point)``."""
        if not len(self.lane_ids):
            return []
        s0 = np.einsum("ij,ij->i", p0 - self.mid, self.fwd)
        s1 = np.einsum("ij,ij->i", p1 - self.mid, self.fwd)
        hit = (s0 <= 0.0) & (s1 > 0.0)
        out = []
        for i in np.flatnonzero(hit):
            frac = float(-s0[i] / (s1[i] - s0[i]))
            q = p0 + frac * (p1 - p0)
            lateral = abs(float((q - self.mid[i]) @ self.side[i]))
            if lateral <= self.half[i] + margin_m:
                out.append((int(i), frac, q, lateral - self.half[i]))
        # the line whose segment the bumper met most squarely first; ties by index for determinism
        out.sort(key=lambda item: (item[3], item[0]))
        return [(i, frac, q) for i, frac, q, _ in out]


class _LaneLocator:
    """Finds the lane under a pose when the sample does not name one (vectorized over all segments)."""

    def __init__(self, hdmap: HDMap) -> None:
        a, b, owner, offset, width = [], [], [], [], []
        self.lane_ids = list(hdmap.lanes)
        for k, lane_id in enumerate(self.lane_ids):
            lane = hdmap.lanes[lane_id]
            if not lane.allows_cars:
                continue
            acc = 0.0
            for p, q in zip(lane.shape[:-1], lane.shape[1:]):
                seg_len = float(np.hypot(*(q - p)))
                if seg_len < 1e-9:
                    continue
                a.append(p)
                b.append(q)
                owner.append(k)
                offset.append(acc)
                width.append(lane.width_m)
                acc += seg_len
        self.a = np.array(a, float).reshape(-1, 2)
        self.d = np.array(b, float).reshape(-1, 2) - self.a
        self.len2 = np.einsum("ij,ij->i", self.d, self.d)
        self.owner = np.array(owner, int)
        self.offset = np.array(offset, float)
        self.half_width = np.array(width, float) / 2.0
        self.seg_yaw = np.arctan2(self.d[:, 1], self.d[:, 0])

    def locate(self, x_m: float, y_m: float, yaw_rad: float) -> Optional[tuple[str, float]]:
        """``(lane id, position on it [m])`` of the best-matching lane, or ``None`` off the road."""
        if not len(self.owner):
            return None
        p = np.array([x_m, y_m])
        t = np.clip(np.einsum("ij,ij->i", p - self.a, self.d) / self.len2, 0.0, 1.0)
        dist = np.hypot(*(self.a + t[:, None] * self.d - p).T)
        dyaw = np.abs((self.seg_yaw - yaw_rad + math.pi) % (2 * math.pi) - math.pi)
        # a lane the ego drives along, not one it crosses; internal lanes overlap, so heading decides
        ok = (dist <= self.half_width + 0.5) & (dyaw < math.radians(60.0))
        if not ok.any():
            return None
        cost = np.where(ok, dist + 2.0 * dyaw, np.inf)
        j = int(np.argmin(cost))
        return self.lane_ids[self.owner[j]], float(self.offset[j] + t[j] * math.sqrt(self.len2[j]))


class Judge:
    """Scores one episode from ground-truth samples (rules in the module docstring).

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
        self._lines = _StopLineTable(hdmap)
        self._locator: Optional[_LaneLocator] = None  # built on first need: most loops always know the lane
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
        return (self._completion
                * c.red_penalty ** self.count("red_violation")
                * c.amber_penalty ** self.count("amber_violation")
                * c.collision_penalty ** self.count("collision")
                * c.false_stop_penalty ** self.count("false_stop"))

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
            "events": [e.to_dict() for e in self._events],
        }

    def update(self, sample: JudgeSample) -> list[Event]:
        """Judge one step; returns the events of this step.

        Raises:
            JudgeError: a non-finite pose or time, or time running backwards (no :meth:`reset`).
        """
        self._check(sample)
        self._advance_route(sample)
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
                raise JudgeError(f"judge sample at t={s.t_s}: {name} = {getattr(s, name)!r} is not finite",
                                 "feed the judge the ego's true state")
        if self._prev is not None and s.t_s < self._prev.t_s:
            raise JudgeError(f"judge sample time went backwards ({s.t_s} s after {self._prev.t_s} s)",
                             "call Judge.reset() between episodes")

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
            self._locator = _LaneLocator(self.map)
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
        """The state of the connection from ``lane_id``'s approach to ``next_edge`` (see module docstring)."""
        links: list[Link] = []
        how = "none"
        if next_edge:
            links = [l for l in self.map.signalized_links_from(lane_id) if self._edge(l.to_lane) == next_edge]
            how = "lane"
            if not links:
                if any(self._edge(to) == next_edge and not tls for to, _via, _d, tls in self.map.outgoing(lane_id)):
                    return _Movement(SignalState.OFF, None, "unsignalized", next_edge)
                links = [l for other in self.map.lanes_of_edge(self._edge(lane_id))
                         for l in self.map.signalized_links_from(other) if self._edge(l.to_lane) == next_edge]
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
            out.append(self._crossing_event(t, q, lane_id, m, p))
        return out

    def _crossing_event(self, t: float, q: np.ndarray, lane_id: str, m: _Movement, p: _Pass) -> Event:
        c = self.config
        where = f"crossed {lane_id}'s stop line towards {m.next_edge or '(route ends)'}"
        if m.how == "approach":
            where += f" (lane {lane_id} has no link there: judged by the approach's links, lane change around the signal)"
        elif m.how == "own":
            where += " (route does not continue here: judged by the lane's own links)"
        if m.state.stops_traffic:
            kind, detail = "red_violation", f"{where} on {m.state.name}"
        elif m.state == SignalState.YELLOW:
            onset = p.yellow_onset
            if onset is None:
                kind, detail = "crossed", f"{where} on YELLOW; yellow onset not observed"
            else:
                t_on, d_on, v_on, observed = onset
                bound = v_on * c.t_reaction_s + v_on**2 / (2.0 * c.b_comf_mps2)
                numbers = (f"at yellow {'onset' if observed else 'first seen'} t={t_on:.2f} s: "
                           f"d={d_on:.1f} m, v={v_on:.1f} m/s, v*t_r+v^2/2b={bound:.1f} m")
                if can_stop(d_on, v_on, c.t_reaction_s, c.b_comf_mps2):
                    kind, detail = "amber_violation", f"{where} on YELLOW; could have stopped {numbers}"
                else:
                    kind, detail = "crossed", f"{where} on YELLOW inside the dilemma zone {numbers}"
        else:
            kind, detail = "crossed", f"{where} on {m.state.name}"
        return Event(t, kind, float(q[0]), float(q[1]), m.link.tls_id if m.link else "",
                     m.link.index if m.link else -1, m.state.name, detail, lane_id)

    # ------------------------------------------------------------------ the approach ahead
    def _judge_approach(self, s: JudgeSample, out: list[Event]) -> Optional[str]:
        """Amber onset, correct stops and false stops at the stop line ahead; returns its edge."""
        located = self._locate(s)
        if located is None:
            return None
        lane_id, pos_m = located
        ns = self.map.next_stop(lane_id, pos_m, self._route[self._cursor:])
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
        d = ns.distance_m
        c = self.config

        if m.state == SignalState.YELLOW and p.last_state != SignalState.YELLOW:
            p.yellow_onset = (s.t_s, d, s.speed_mps, p.last_state is not None)
        elif m.state == SignalState.GREEN:
            p.yellow_onset = None  # a new cycle: the next yellow has its own onset
            if p.last_state != SignalState.GREEN:
                p.green_since_s = s.t_s
        p.last_state = m.state

        tls_id, index = (m.link.tls_id, m.link.index) if m.link else ("", -1)
        leader_near = s.leader_gap_m is not None
        if m.state.stops_traffic and not p.stopped_correctly and s.speed_mps < c.stop_speed_mps:
            queued = (leader_near and s.leader_gap_m <= c.queue_gap_m and d <= c.queue_range_m
                      and (s.leader_speed_mps or 0.0) < c.queue_leader_speed_mps)
            if 0.0 <= d <= c.stop_window_m or queued:
                p.stopped_correctly = True
                why = (f"stopped {d:.1f} m before the line" if d <= c.stop_window_m
                       else f"queued {s.leader_gap_m:.1f} m behind a stopped leader, {d:.1f} m before the line")
                out.append(Event(s.t_s, "stopped_correctly", s.x_m, s.y_m, tls_id, index, m.state.name,
                                 f"{why} of {ns.lane_id} on {m.state.name}", ns.lane_id))
        if (m.state == SignalState.GREEN and not p.false_stop and s.speed_mps < c.false_stop_speed_mps
                and 0.0 <= d <= c.false_stop_range_m
                and not (leader_near and s.leader_gap_m <= c.false_stop_leader_m)
                and p.green_since_s is not None and s.t_s - p.green_since_s >= c.false_stop_grace_s):
            p.false_stop = True
            out.append(Event(s.t_s, "false_stop", s.x_m, s.y_m, tls_id, index, m.state.name,
                             f"{s.speed_mps:.1f} m/s {d:.1f} m before {ns.lane_id}'s GREEN line, "
                             f"green for {s.t_s - p.green_since_s:.1f} s, no leader within {c.false_stop_leader_m:.0f} m",
                             ns.lane_id))
        return edge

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
            out.append(Event(s.t_s, "hard_brake", s.x_m, s.y_m,
                             detail=f"a={s.accel_mps2:.1f} m/s^2 < -{c.hard_brake_mps2:.1f} m/s^2 at {s.speed_mps:.1f} m/s"))
        elif self._braking and s.accel_mps2 > -(c.hard_brake_mps2 - c.hard_brake_hysteresis_mps2):
            self._braking = False
        overlap = (c.leader_overlap_is_collision and s.leader_gap_m is not None and s.leader_gap_m < 0.0)
        contact = bool(s.collision) or overlap
        if contact and not self._in_contact:
            why = "SUMO reported a collision" if s.collision else f"footprint overlap with the leader (gap {s.leader_gap_m:.2f} m)"
            out.append(Event(s.t_s, "collision", s.x_m, s.y_m, detail=f"{why} at {s.speed_mps:.1f} m/s"))
        self._in_contact = contact
        return out
