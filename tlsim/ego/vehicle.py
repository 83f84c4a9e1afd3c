"""The ego vehicle: highway-env's kinematic bicycle on a lane network built from the SUMO lanes.

The route's lanes become highway-env ``PolyLaneFixedWidth`` lanes; highway-env's
``ControlledVehicle.steering_control`` keeps the ego on the lane the route runs on at its
position (lane changes in the route become smooth lateral moves). The agent commands only
longitudinal acceleration, bounded by physical limits.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from tlsim.ego.path import RoutePath
from tlsim.errors import TlsimError
from tlsim.hdmap.map import HDMap


@dataclass(frozen=True)
class EgoLimits:
    """Physical limits: acceleration range [m/s^2] and top speed [m/s]."""

    max_accel_mps2: float = 3.0
    max_decel_mps2: float = 8.0
    max_speed_mps: float = 25.0


class EgoVehicle:
    """Kinematic ego following its route.

    Args:
        hdmap: the map.
        lane_path: the route's lanes (internal junction lanes included).
        front_s_m: initial arclength of the front bumper along the path [m].
        speed_mps: initial speed [m/s].
        length_m, width_m: size [m].
        limits: acceleration and speed limits.
    """

    def __init__(
        self,
        hdmap: HDMap,
        lane_path: Sequence[str],
        front_s_m: float,
        speed_mps: float,
        length_m: float = 4.6,
        width_m: float = 1.85,
        limits: EgoLimits = EgoLimits(),
    ) -> None:
        # lazy: highway_env takes over 1 s to import (it registers gymnasium envs); only driving an ego needs it
        from highway_env.road.road import Road, RoadNetwork

        PolyLaneFixedWidth, ControlledVehicle = _highway_classes()
        self._front_s = None
        self.path = RoutePath(hdmap, lane_path)
        self.length_m, self.width_m, self.limits = length_m, width_m, limits
        network = RoadNetwork()
        self._lane_index = {}
        # One highway-env lane per path segment owner, chained p0 -> p1 -> ...
        for k, lid in enumerate(self.path.lane_ids):
            pts = self.path.segment_points(k)
            if len(pts) < 2:
                continue
            lane = hdmap.lanes[lid]
            network.add_lane(
                f"p{k}",
                f"p{k + 1}",
                PolyLaneFixedWidth([tuple(p) for p in pts], width=lane.width_m, speed_limit=lane.speed_mps),
            )
            self._lane_index[k] = (f"p{k}", f"p{k + 1}", 0)
        if not self._lane_index:
            raise TlsimError("the ego route has no drivable lane geometry", "check the route's lanes")
        road = Road(network=network, vehicles=[])
        cs = max(front_s_m - 0.5 * length_m, 0.0)
        x, y, yaw = self.path.pose_at(cs)
        first = self._index_at(cs)
        self._veh = ControlledVehicle(
            road, np.array([x, y], float), heading=yaw, speed=float(speed_mps), target_lane_index=first
        )
        # highway-env's bicycle uses LENGTH as the wheelbase-ish scale of the heading rate.
        self._veh.LENGTH = length_m
        self._veh.WIDTH = width_m
        self.accel_mps2 = 0.0
        self.steering_rad = 0.0
        self.distance_m = 0.0

    def _index_at(self, s_m: float):
        k = self.path.owner_at(s_m)
        while k not in self._lane_index and k > 0:
            k -= 1
        return self._lane_index.get(k, next(iter(self._lane_index.values())))

    # ------------------------------------------------------------------ state
    @property
    def center_xy(self) -> tuple[float, float]:
        return float(self._veh.position[0]), float(self._veh.position[1])

    @property
    def yaw_rad(self) -> float:
        return float(self._veh.heading)

    @property
    def speed_mps(self) -> float:
        return float(self._veh.speed)

    @property
    def front_xy(self) -> tuple[float, float]:
        """Front bumper centre [m] (what SUMO calls the vehicle position)."""
        x, y = self.center_xy
        h = 0.5 * self.length_m
        return x + h * math.cos(self.yaw_rad), y + h * math.sin(self.yaw_rad)

    @property
    def front_s_m(self) -> float:
        """Arclength of the front bumper along the route path [m]."""
        if self._front_s is None:  # the loop asks many times per step; the pose changes only in step()
            x, y = self.front_xy
            self._front_s = self.path.project(x, y)
        return self._front_s

    @property
    def lane_id(self) -> str:
        """The route lane at the front bumper."""
        return self.path.lane_at(self.front_s_m)

    @property
    def finished(self) -> bool:
        return self.front_s_m >= self.path.length_m - 0.5

    # ------------------------------------------------------------------ control
    def step(self, accel_mps2: float, dt_s: float) -> None:
        """Apply ``accel_mps2`` (clipped to the limits; no reversing) for ``dt_s`` seconds."""
        from highway_env.vehicle.kinematics import Vehicle  # lazy: highway_env, as in __init__

        if not math.isfinite(accel_mps2):
            raise TlsimError(
                f"the agent returned a non-finite acceleration ({accel_mps2})", "return a finite number in m/s^2"
            )
        lim = self.limits
        a = float(np.clip(accel_mps2, -lim.max_decel_mps2, lim.max_accel_mps2))
        v = self.speed_mps
        if v + a * dt_s < 0.0:
            a = -v / dt_s  # stop exactly, never reverse
        if v + a * dt_s > lim.max_speed_mps:
            a = (lim.max_speed_mps - v) / dt_s
        cs = self.path.project(*self.center_xy)
        target = self._index_at(cs + max(2.0, 0.5 * v))
        self._veh.target_lane_index = target
        steer = float(self._veh.steering_control(target)) if v > 0.05 else 0.0
        x0, y0 = self.center_xy
        Vehicle.act(self._veh, {"steering": steer, "acceleration": a})
        Vehicle.step(self._veh, dt_s)
        self._front_s = None
        self._veh.speed = max(0.0, float(self._veh.speed))
        self.accel_mps2, self.steering_rad = a, steer
        self.distance_m += math.hypot(self.center_xy[0] - x0, self.center_xy[1] - y0)


@functools.lru_cache(maxsize=1)
def _highway_classes():
    """highway-env's lane and controlled vehicle, with the two hot spots of a step made O(1) in Python.

    * ``local_coordinates``: highway-env walks the lane's 1 m curve samples backwards in Python,
      projecting onto each until one projects forward (~100 numpy calls per query); this does
      the same search with one vectorised projection, so it returns the same (lon, lat).
    * ``on_state_update``: highway-env searches every lane of the network for the closest one
      (``get_closest_lane_index``) after each step; the ego's lane comes from its route path
      instead, so the vehicle keeps following the lane it is steered along.
    """
    # lazy: highway_env takes over 1 s to import (it registers gymnasium envs); only driving an ego needs it
    from highway_env.road.lane import PolyLaneFixedWidth
    from highway_env.vehicle.controller import ControlledVehicle  # lazy: see above

    class RouteLane(PolyLaneFixedWidth):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            poses = self.curve.poses
            self._origin = np.array([p.position for p in poses])
            self._normal = np.array([p.normal for p in poses])
            self._ortho = np.array([p.orthonormal for p in poses])

        def local_coordinates(self, position) -> tuple[float, float]:
            d = np.asarray(position, float) - self._origin
            lon = d[:, 0] * self._normal[:, 0] + d[:, 1] * self._normal[:, 1]
            lat = d[:, 0] * self._ortho[:, 0] + d[:, 1] * self._ortho[:, 1]
            s = self.curve.s_samples
            n = len(s)
            # highway-env's order: the last pose, then poses n-2 .. 1 backwards, else the first.
            if lon[-1] >= 0:
                i = n - 1
            else:
                ahead = np.nonzero(lon[1 : n - 1] >= 0)[0]
                i = int(ahead[-1]) + 1 if len(ahead) else 0
            return float(s[i] + lon[i]), float(lat[i])  # s[0] = 0

    class RouteVehicle(ControlledVehicle):
        def on_state_update(self) -> None:
            self.lane_index = self.target_lane_index
            self.lane = self.road.network.get_lane(self.lane_index)

    return RouteLane, RouteVehicle
