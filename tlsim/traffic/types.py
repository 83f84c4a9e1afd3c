"""Plain data read out of SUMO each step (no libsumo here)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from tlsim.signals import SignalState


@dataclass(frozen=True)
class VehicleState:
    """One vehicle at one instant.

    Attributes:
        id: SUMO vehicle id.
        type_id: SUMO vType id (``car``, ``van``, ``truck``, ``bus``, ...).
        vclass: SUMO vehicle class (``passenger``, ``truck``, ...).
        x_m, y_m, z_m: position of the *front bumper centre* (SUMO's convention) [m].
        yaw_rad: heading, counter-clockwise from +x (east) [rad].
        speed_mps: speed [m/s].
        length_m, width_m, height_m: dimensions [m].
        lane_id: lane it is on ('' when off-lane).
        color: RGBA 0..255.
    """

    id: str
    type_id: str
    vclass: str
    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float
    speed_mps: float
    length_m: float
    width_m: float
    height_m: float
    lane_id: str
    color: tuple[int, int, int, int]

    @property
    def center_xy(self) -> tuple[float, float]:
        """Centre of the vehicle footprint [m] (half a length behind the front bumper)."""
        half = 0.5 * self.length_m
        return (self.x_m - half * math.cos(self.yaw_rad), self.y_m - half * math.sin(self.yaw_rad))


@dataclass(frozen=True)
class NextSignal:
    """One upcoming signal on a vehicle's route, from ``vehicle.getNextTLS``.

    Attributes:
        tls_id: traffic light id.
        link_index: index of the controlled link (connection) the vehicle will use.
        distance_m: distance from the front bumper to the stop line [m].
        state: current state of that link.
    """

    tls_id: str
    link_index: int
    distance_m: float
    state: SignalState


def sumo_angle_to_yaw(angle_deg: float) -> float:
    """SUMO angle (degrees clockwise from north) -> yaw [rad] counter-clockwise from east."""
    return math.radians(90.0 - angle_deg)


def yaw_to_sumo_angle(yaw_rad: float) -> float:
    """Yaw [rad] counter-clockwise from east -> SUMO angle (degrees clockwise from north, 0..360)."""
    return (90.0 - math.degrees(yaw_rad)) % 360.0
