"""An arclength-parametrised path along the ego's route lanes."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from tlsim.hdmap.map import HDMap


class RoutePath:
    """The centreline of a lane sequence, addressed by arclength ``s`` [m].

    Args:
        hdmap: the map holding the lanes.
        lane_ids: consecutive lanes (internal junction lanes included), e.g. from
            :meth:`HDMap.route_lane_path`.
    """

    #: A lane change (two consecutive lanes of one edge) starts this far before the end of the
    #: first lane [m] and takes this long [m].
    LANE_CHANGE_LEAD_M = 60.0
    LANE_CHANGE_LENGTH_M = 20.0

    def __init__(self, hdmap: HDMap, lane_ids: Sequence[str]) -> None:
        self.lane_ids = list(lane_ids)
        self._speed = [hdmap.lanes[lid].speed_mps for lid in self.lane_ids]
        pts: list[np.ndarray] = []
        owner: list[int] = []
        skip_to = 0.0  # arclength on the next lane where a lane change lands
        for k, lid in enumerate(self.lane_ids):
            lane = hdmap.lanes[lid]
            shape = lane.shape
            nxt = hdmap.lanes[self.lane_ids[k + 1]] if k + 1 < len(self.lane_ids) else None
            if skip_to > 0:
                shape = _cut(shape, skip_to, None)
                skip_to = 0.0
            if nxt is not None and nxt.edge_id == lane.edge_id and not lane.internal:
                # Lane change: leave this lane early and join the neighbour further along.
                already = lane.length_m - _length(shape)
                leave = max(already, lane.length_m - self.LANE_CHANGE_LEAD_M)
                shape = _cut(lane.shape, already, leave)
                skip_to = min(nxt.length_m - 1.0, leave + self.LANE_CHANGE_LENGTH_M)
            if pts and np.allclose(pts[-1][-1], shape[0], atol=1e-3):
                shape = shape[1:]
            if len(shape):
                pts.append(shape)
                owner.extend([k] * len(shape))
        self.points = np.vstack(pts)
        seg = np.diff(self.points, axis=0)
        seg_len = np.hypot(seg[:, 0], seg[:, 1])
        keep = np.concatenate([[True], seg_len > 1e-6])
        self.points = self.points[keep]
        self._owner = np.asarray(owner)[keep]
        seg = np.diff(self.points, axis=0)
        self._seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self._s = np.concatenate([[0.0], np.cumsum(self._seg_len)])
        self._heading = np.arctan2(seg[:, 1], seg[:, 0])

    @property
    def length_m(self) -> float:
        """Total path length [m]."""
        return float(self._s[-1])

    def _locate(self, s_m: float) -> tuple[float, int]:
        """``s_m`` clamped to the path, and the index of the segment it lies on."""
        # Scalar min/max, not np.clip: these run several times per simulation step.
        s = min(max(float(s_m), 0.0), self.length_m)
        i = int(np.searchsorted(self._s, s, side="right")) - 1
        return s, min(max(i, 0), len(self._seg_len) - 1)

    def pose_at(self, s_m: float) -> tuple[float, float, float]:
        """``(x [m], y [m], yaw [rad])`` at arclength ``s_m`` (clamped to the path)."""
        s, i = self._locate(s_m)
        t = (s - self._s[i]) / max(self._seg_len[i], 1e-9)
        p = self.points[i] + t * (self.points[i + 1] - self.points[i])
        return float(p[0]), float(p[1]), float(self._heading[i])

    def lane_at(self, s_m: float) -> str:
        """Id of the lane the path runs on at ``s_m``."""
        s, i = self._locate(s_m)
        return self.lane_ids[int(self._owner[i + 1])]

    def owner_at(self, s_m: float) -> int:
        """Index into ``lane_ids`` of the lane the path runs on at ``s_m``."""
        s, i = self._locate(s_m)
        return int(self._owner[i + 1])

    def segment_points(self, k: int) -> np.ndarray:
        """The path points owned by lane ``k``, with the previous point prepended for continuity."""
        idx = np.nonzero(self._owner == k)[0]
        if not len(idx):
            return np.zeros((0, 2))
        start = max(int(idx[0]) - 1, 0)
        return self.points[start : int(idx[-1]) + 1]

    def speed_limit_at(self, s_m: float) -> float:
        """Speed limit [m/s] of the lane at ``s_m``."""
        return self._speed[self.lane_ids.index(self.lane_at(s_m))]

    def project(self, x_m: float, y_m: float) -> float:
        """Arclength [m] of the path point nearest to (x, y)."""
        a = self.points[:-1]
        seg = self.points[1:] - a
        t = np.clip(
            ((x_m - a[:, 0]) * seg[:, 0] + (y_m - a[:, 1]) * seg[:, 1]) / np.maximum(self._seg_len**2, 1e-12), 0, 1
        )
        q = a + seg * t[:, None]
        d = np.hypot(q[:, 0] - x_m, q[:, 1] - y_m)
        i = int(np.argmin(d))
        return float(self._s[i] + t[i] * self._seg_len[i])


def _length(shape: np.ndarray) -> float:
    return float(np.sum(np.hypot(*np.diff(shape, axis=0).T)))


def _cut(shape: np.ndarray, s0: float, s1) -> np.ndarray:
    """The part of polyline ``shape`` between arclengths ``s0`` and ``s1`` (``None`` = the end) [m]."""
    seg = np.hypot(*np.diff(shape, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    s1 = s[-1] if s1 is None else min(float(s1), s[-1])
    s0 = max(0.0, min(float(s0), s1))
    inner = s[(s > s0) & (s < s1)]
    ts = np.concatenate([[s0], inner, [s1]])
    return np.stack([np.interp(ts, s, shape[:, 0]), np.interp(ts, s, shape[:, 1])], axis=1)
