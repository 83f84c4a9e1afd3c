"""A ground-truth route driver: the stage-1 ego for ``tlsim.run``.

It follows the route centreline, keeps its distance to the leader and stops for
red (and for yellow when it can stop) using SUMO's *true* next-signal state. The
closed loop replaces the ground truth with perception; this driver remains the
reference "oracle" behaviour.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from tlsim.ego.idm import IdmParams, can_stop, idm_accel
from tlsim.ego.path import RoutePath
from tlsim.signals import SignalState
from tlsim.traffic.session import TrafficSession


@dataclass
class EgoKinematics:
    """Longitudinal state along the path: arclength ``s_m`` [m], speed ``v_mps`` [m/s], accel [m/s^2]."""

    s_m: float
    v_mps: float
    a_mps2: float = 0.0


class OracleRouteDriver:
    """Drives the ego of ``session`` along ``path`` with IDM and the true signal state.

    Args:
        session: a started session whose ego is under external control.
        path: the ego's route centreline.
        idm: car-following parameters.
        stop_gap_m: where to stop: this far before the stop line [m].
    """

    def __init__(
        self, session: TrafficSession, path: RoutePath, idm: IdmParams = IdmParams(), stop_gap_m: float = 1.0
    ) -> None:
        self.session = session
        self.path = path
        self.idm = idm
        self.stop_gap_m = stop_gap_m
        self.state: Optional[EgoKinematics] = None
        self._committed: set[tuple[str, int]] = set()

    def step(self, dt_s: float) -> Optional[EgoKinematics]:
        """Choose an acceleration, integrate one step and place the ego in SUMO. ``None`` before departure."""
        s = self.session
        if not s.ego_present():
            return None
        if self.state is None:
            ego = s.ego_state()
            self.state = EgoKinematics(self.path.project(ego.x_m, ego.y_m), ego.speed_mps)
        st = self.state
        v_des = self.path.speed_limit_at(st.s_m)
        acc = idm_accel(st.v_mps, v_des, p=self.idm)
        leader = s.ego_leader()
        if leader is not None:
            acc = min(acc, idm_accel(st.v_mps, v_des, leader[1], leader[2], self.idm))
        for sig in s.ego_next_signals()[:1]:
            key = (sig.tls_id, sig.link_index)
            must_stop = sig.state.stops_traffic
            if sig.state == SignalState.YELLOW and key not in self._committed:
                must_stop = can_stop(sig.distance_m - self.stop_gap_m, st.v_mps)
                if not must_stop:
                    self._committed.add(key)
            if sig.state == SignalState.GREEN:
                self._committed.discard(key)
            if must_stop:
                acc = min(acc, idm_accel(st.v_mps, v_des, max(sig.distance_m - self.stop_gap_m, 0.01), 0.0, self.idm))
        v_new = max(0.0, st.v_mps + acc * dt_s)
        st.s_m = min(self.path.length_m, st.s_m + 0.5 * (st.v_mps + v_new) * dt_s)
        st.v_mps, st.a_mps2 = v_new, acc
        x, y, yaw = self.path.pose_at(st.s_m)
        lane = self.path.lane_at(st.s_m)
        s.move_ego(x, y, yaw, v_new, lane_id=lane)
        return st
