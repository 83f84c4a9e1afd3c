"""What the judge reads and writes: one step's ground truth, its thresholds, its events.

Units are in the names (``_s`` seconds, ``_m`` metres, ``_mps`` m/s, ``_mps2`` m/s^2, ``_rad``
radians); positions are SUMO network coordinates [m]. The rules are in :mod:`tlsim.judge`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Literal, Mapping, Optional

from tlsim.errors import ConfigError, TlsimError

EventKind = Literal[
    "red_violation", "amber_violation", "stopped_correctly", "false_stop", "collision", "hard_brake", "crossed"
]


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
    """Thresholds and score weights of the judge (the rules are in :mod:`tlsim.judge`).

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
        b_max_mps2: the hardest the ego can brake [m/s^2]: the red margin's stopping distance
            (:mod:`tlsim.judge.margins`).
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
    b_max_mps2: float = 6.0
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
                raise ConfigError(
                    f"judge config: {f.name} = {value!r} must be a finite number >= 0",
                    f"set {f.name} to a non-negative value",
                )
            if f.name.endswith("_penalty") and not 0.0 < value <= 1.0:
                raise ConfigError(
                    f"judge config: {f.name} = {value!r} must lie in (0, 1]",
                    "a penalty is the factor the score is multiplied by per event",
                )
        if self.hard_brake_hysteresis_mps2 > self.hard_brake_mps2:
            raise ConfigError(
                "judge config: hard_brake_hysteresis_mps2 exceeds hard_brake_mps2",
                "use a hysteresis smaller than the hard-braking threshold",
            )
        if self.pass_reset_m <= self.stop_window_m:
            raise ConfigError(
                "judge config: pass_reset_m must exceed stop_window_m",
                "a pass must not end while the ego waits at its stop line",
            )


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
