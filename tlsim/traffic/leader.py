"""A scripted leader: a SUMO vehicle ahead of the ego on its route that runs the light or stops hard.

The two signal scenarios planners meet in the field and the catalogue lacked: a leader that runs
the yellow or the red (the ego must not follow it), and a leader that brakes hard at yellow onset
(the ego must not hit it). The leader departs with the ego, ``gap_m`` ahead of it on the ego's
start lane, at the ego's departure speed, and follows the ego's route; SUMO drives it like any
car, except:

* ``runs_red``: speed mode 7 (safe speed, acceleration and deceleration limits kept; right of way
  and red lights ignored) from the start: it drives through every yellow and red;
* ``runs_yellow``: while its next signal is yellow it ignores it the same way, and it obeys red;
* ``stops_hard``: at the first yellow onset of its next signal within ``trigger_m`` it brakes to a
  stop at ``decel_mps2``, then waits until that signal is green again;
* ``normal``: a plain car (a control for the three).

Lane changes are off, so it stays in the ego's lane. Used by :class:`~tlsim.traffic.TrafficSession`
(``leader=``); suite cases and scenes name it as ``leader: {behaviour: runs_red, gap_m: 25}``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from tlsim.errors import ConfigError

LEADER_ID = "leader"
LEADER_TYPE = "tlsim_leader"
BEHAVIOURS = ("runs_red", "runs_yellow", "stops_hard", "normal")

#: SUMO speed modes: the default (every check) and one that ignores signals and right of way.
SPEED_MODE_DEFAULT = 31
SPEED_MODE_IGNORE_SIGNALS = 7


@dataclass(frozen=True)
class LeaderSpec:
    """The leader of a case or scene.

    Attributes:
        behaviour: ``runs_red``, ``runs_yellow``, ``stops_hard`` or ``normal`` (module docstring).
        gap_m: bumper-to-bumper gap ahead of the ego at departure [m].
        vtype: SUMO vehicle type to copy (``DEFAULT_VEHTYPE``, or one the scene's routes define).
        decel_mps2: the hard stop's deceleration [m/s^2] (``stops_hard``).
        trigger_m: ``stops_hard`` reacts to a yellow onset no farther than this from the line [m].
        length_m: the leader's length [m].
    """

    behaviour: Literal["runs_red", "runs_yellow", "stops_hard", "normal"] = "runs_red"
    gap_m: float = 20.0
    vtype: str = "DEFAULT_VEHTYPE"
    decel_mps2: float = 7.0
    trigger_m: float = 120.0
    length_m: float = 4.6

    def __post_init__(self) -> None:
        if self.behaviour not in BEHAVIOURS:
            raise ConfigError(f"leader behaviour {self.behaviour!r} is unknown", f"use one of: {', '.join(BEHAVIOURS)}")
        for name in ("gap_m", "decel_mps2", "trigger_m", "length_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0 < value < 1e4):
                raise ConfigError(f"leader {name} {value!r} is not a positive number", f"pass {name} > 0")


class Leader:
    """The leader in one running simulation (``api`` is the session's libsumo module or TraCI connection)."""

    def __init__(self, spec: LeaderSpec) -> None:
        self.spec = spec
        self._seen = False
        self._stopping = False
        self._last_state = ""

    def insert(self, api, route_id: str, lane_index: str, depart_s: float, ego_pos_m: float, speed_mps: float) -> None:
        """Add the leader on the ego's route, ``gap_m`` plus its own length ahead of the ego's front bumper."""
        s = self.spec
        if s.vtype not in api.vehicletype.getIDList():
            raise ConfigError(
                f"leader vtype '{s.vtype}' is not defined", "use DEFAULT_VEHTYPE or a type from the routes"
            )
        api.vehicletype.copy(s.vtype, LEADER_TYPE)
        api.vehicletype.setLength(LEADER_TYPE, s.length_m)
        api.vehicletype.setEmergencyDecel(LEADER_TYPE, max(9.0, s.decel_mps2))
        api.vehicletype.setColor(LEADER_TYPE, (200, 40, 40, 255))
        # SUMO's departPos is the front bumper: the ego's front plus the gap plus the leader's length.
        pos = ego_pos_m + s.gap_m + s.length_m
        api.vehicle.add(
            LEADER_ID,
            route_id,
            typeID=LEADER_TYPE,
            depart=repr(depart_s),
            departLane=lane_index,
            departPos=repr(pos),
            departSpeed=repr(speed_mps),
        )

    @property
    def seen(self) -> bool:
        """The leader has been in the network."""
        return self._seen

    def update(self, api, departed: bool) -> None:
        """Apply the behaviour for the coming step; ``departed``: the leader is in the network."""
        if not departed:
            return
        veh = api.vehicle
        if not self._seen:
            self._seen = True
            veh.setLaneChangeMode(LEADER_ID, 0)
            if self.spec.behaviour == "runs_red":
                veh.setSpeedMode(LEADER_ID, SPEED_MODE_IGNORE_SIGNALS)
        ahead = veh.getNextTLS(LEADER_ID)
        state, distance = (ahead[0][3], ahead[0][2]) if ahead else ("", math.inf)
        if self.spec.behaviour == "runs_yellow":
            veh.setSpeedMode(LEADER_ID, SPEED_MODE_IGNORE_SIGNALS if state in ("y", "Y") else SPEED_MODE_DEFAULT)
        elif self.spec.behaviour == "stops_hard":
            onset = state in ("y", "Y") and self._last_state not in ("y", "Y")
            if not self._stopping and onset and distance <= self.spec.trigger_m:
                self._stopping = True
                veh.setDecel(LEADER_ID, self.spec.decel_mps2)
                veh.setSpeed(LEADER_ID, 0.0)
            elif self._stopping and state in ("g", "G"):
                self._stopping = False
                veh.setSpeed(LEADER_ID, -1.0)  # back to SUMO's own driving
        self._last_state = state
