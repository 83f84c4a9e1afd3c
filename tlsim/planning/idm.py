"""highway-env's Intelligent Driver Model, used on a virtual straight road.

The planner asks highway-env's ``IDMVehicle.acceleration`` for the ego on a straight lane
with a (possibly virtual) front vehicle placed at the gap it wants to keep, so car following
uses highway-env's parameters exactly (comfort accel 3 m/s^2, decel 5 m/s^2, time gap 1.5 s,
centre-to-centre standstill distance 10 m).
"""

from __future__ import annotations

from typing import Optional

import numpy as np


class HighwayEnvIdm:
    """IDM acceleration from highway-env for given speeds and gaps."""

    def __init__(self, ego_length_m: float = 4.6) -> None:
        # lazy: highway_env takes over 1 s to import (it registers gymnasium envs); only IDM agents need it
        from highway_env.road.lane import StraightLane
        from highway_env.road.road import Road, RoadNetwork  # lazy: see above
        from highway_env.vehicle.behavior import IDMVehicle  # lazy: see above
        from highway_env.vehicle.kinematics import Vehicle  # lazy: see above

        net = RoadNetwork()
        net.add_lane("a", "b", StraightLane([0.0, 0.0], [100000.0, 0.0], speed_limit=50.0))
        road = Road(network=net, vehicles=[])
        self.ego = IDMVehicle(road, np.array([0.0, 0.0]), heading=0.0, speed=0.0)
        self.ego.LENGTH = ego_length_m
        self.front = Vehicle(road, np.array([50.0, 0.0]), heading=0.0, speed=0.0)
        self.ego_length_m = ego_length_m
        #: centre-to-centre standstill distance highway-env keeps [m]
        self.distance_wanted_m = float(IDMVehicle.DISTANCE_WANTED)

    def accel(
        self,
        speed_mps: float,
        target_speed_mps: float,
        gap_m: Optional[float] = None,
        front_speed_mps: float = 0.0,
        front_length_m: float = 4.5,
    ) -> float:
        """Acceleration [m/s^2] at ``speed_mps`` towards ``target_speed_mps``, following a front vehicle
        ``gap_m`` ahead (bumper to bumper) at ``front_speed_mps``; no front vehicle when ``gap_m`` is None."""
        ego = self.ego
        ego.speed = float(speed_mps)
        ego.target_speed = float(target_speed_mps)
        ego.lane.speed_limit = max(float(target_speed_mps), 0.1)
        if gap_m is None:
            return float(ego.acceleration(ego, None))
        self.front.LENGTH = front_length_m
        self.front.position = np.array([float(gap_m) + 0.5 * (self.ego_length_m + front_length_m), 0.0])
        self.front.speed = float(front_speed_mps)
        return float(ego.acceleration(ego, self.front))

    def stop_at(self, speed_mps: float, target_speed_mps: float, distance_m: float, margin_m: float = 1.5) -> float:
        """Acceleration that stops the front bumper ``margin_m`` before a line ``distance_m`` ahead.

        highway-env keeps ``distance_wanted_m`` centre to centre at standstill, so the virtual
        obstacle (of zero length) stands that far, less half the ego, less the margin, beyond the line.
        """
        offset = self.distance_wanted_m - 0.5 * self.ego_length_m - margin_m
        return self.accel(speed_mps, target_speed_mps, max(distance_m + offset, 0.01), 0.0, front_length_m=0.0)
