"""Stop-line and lane geometry of the judge, vectorized over the whole map.

Positions are SUMO network coordinates [m], headings counter-clockwise from +x [rad].
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from tlsim.hdmap.map import HDMap


class StopLineTable:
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


class LaneLocator:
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
