"""The HD map: geometry plus the lane -> route -> connection -> link -> head association."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Optional, Sequence

import numpy as np

from tlsim.errors import NetworkError
from tlsim.hdmap import build as _build
from tlsim.hdmap.model import Junction, Lane, Link, MapIndex, NextStop, SignalGroup, SignalHead, StopLine
from tlsim.scenes.schema import SignalsSpec
from tlsim.signals import SignalState


class HDMap:
    """Lanes, stop lines, junctions, signal groups and heads of one SUMO network.

    Build it with :meth:`from_net` or :meth:`from_scene`; it needs no running simulation.

    Attributes:
        lanes: by lane id (normal and internal lanes).
        junctions: by node id.
        links: every signalized vehicle connection.
        groups: signal groups by id.
        heads: every signal head.
        stop_lines: by approach lane id.
    """

    def __init__(self, net_file: Path, lanes, junctions, links, groups, heads, stop_lines, index: MapIndex) -> None:
        self.net_file = Path(net_file)
        self.lanes: dict[str, Lane] = lanes
        self.junctions: dict[str, Junction] = junctions
        self.links: list[Link] = links
        self.groups: dict[str, SignalGroup] = groups
        self.heads: list[SignalHead] = heads
        self.stop_lines: dict[str, StopLine] = stop_lines
        self._index = index
        self._head_xy = np.array([h.position[:2] for h in heads], dtype=float).reshape(-1, 2)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_net(
        cls, net_file: str | Path, additional_files: Sequence[str | Path] = (), signals: SignalsSpec = SignalsSpec()
    ) -> "HDMap":
        """Build the map of ``net_file``.

        Args:
            net_file: a SUMO ``.net.xml`` (or ``.net.xml.gz``).
            additional_files: SUMO additional files whose ``<tlLogic>`` programs SUMO will also run;
                signal groups are formed over every program, so a head is right whichever runs.
            signals: head placement conventions (from ``scene.yaml``).

        Raises:
            NetworkError: the file is missing or malformed, or the network has no traffic lights.
        """
        net = _build.read_net(Path(net_file))
        lanes = _build.build_lanes(net)
        junctions = _build.build_junctions(net)
        files = [Path(a) for a in additional_files]
        additional = _build.read_additional_programs(files)
        durations = _build.read_additional_durations(files)
        links, groups, heads, stop_lines, index = _build.build(net, lanes, additional, signals, durations)
        if not links:
            raise NetworkError(
                f"{Path(net_file).name}: the network has no traffic lights (no signalized connections)",
                "use a network with traffic lights, e.g. build it with netconvert --tls.guess",
            )
        return cls(Path(net_file), lanes, junctions, links, groups, heads, stop_lines, index)

    @classmethod
    def from_scene(cls, scene) -> "HDMap":
        """Build the map of a :class:`~tlsim.scenes.Scene` (its net, additional files and signals spec)."""
        return cls.from_net(scene.net_file, scene.additional_files, scene.spec.signals)

    # ------------------------------------------------------------------ lookups
    @property
    def tls_ids(self) -> list[str]:
        """Ids of the traffic lights that control vehicle links."""
        return sorted({link.tls_id for link in self.links})

    def links_of(self, tls_id: str, link_index: int) -> list[Link]:
        """The connections controlled by one link index."""
        return list(self._index.link_by_key.get((tls_id, link_index), []))

    def heads_for_link(self, tls_id: str, link_index: int) -> list[SignalHead]:
        """The heads that show the state of link ``link_index`` of ``tls_id``."""
        out: list[SignalHead] = []
        seen = set()
        for link in self.links_of(tls_id, link_index):
            if link.group_id in seen:
                continue
            seen.add(link.group_id)
            out.extend(self._index.heads_by_group.get(link.group_id, []))
        return out

    def heads_of_group(self, group_id: str) -> list[SignalHead]:
        return list(self._index.heads_by_group.get(group_id, []))

    def signalized_links_from(self, lane_id: str) -> list[Link]:
        """Signalized connections leaving ``lane_id``."""
        return list(self._index.links_by_from_lane.get(lane_id, []))

    def lanes_of_edge(self, edge_id: str) -> list[str]:
        """Lane ids of an edge, rightmost first."""
        return list(self._index.edge_lanes.get(edge_id, []))

    def outgoing(self, lane_id: str) -> list[tuple[str, str, str, str]]:
        """Connections leaving a lane as ``(to_lane, via_lane, direction, tls_id)``."""
        return list(self._index.outgoing.get(lane_id, []))

    def heads_within(self, x_m: float, y_m: float, radius_m: float) -> list[SignalHead]:
        """Heads whose ground position lies within ``radius_m`` of (x, y), nearest first."""
        if not len(self._head_xy):
            return []
        d = np.hypot(self._head_xy[:, 0] - x_m, self._head_xy[:, 1] - y_m)
        order = np.argsort(d, kind="stable")
        return [self.heads[i] for i in order if d[i] <= radius_m]

    def head_states(self, tls_states: dict[str, str]) -> dict[str, SignalState]:
        """State of every head given ``{tls_id: SUMO state string}``."""
        return {h.id: h.state(tls_states[h.tls_id]) for h in self.heads if h.tls_id in tls_states}

    # ------------------------------------------------------------------ routes
    def next_stop(
        self, lane_id: str, pos_m: float, route: Sequence[str], max_distance_m: float = 2000.0
    ) -> Optional[NextStop]:
        """The next signalized stop line on ``route`` ahead of ``pos_m`` on ``lane_id``.

        Args:
            lane_id: the lane the query point is on (a junction-internal lane is fine).
            pos_m: distance from that lane's start [m].
            route: the route's edge ids, in order.
            max_distance_m: give up beyond this distance [m].

        Returns:
            The stop line, its distance, link and heads; ``None`` if there is none within range.
        """
        if lane_id not in self.lanes:
            return None
        route = list(route)
        lane = self.lanes[lane_id]
        dist = max(0.0, lane.length_m - pos_m)
        current = lane_id
        for _ in range(256):
            if dist > max_distance_m:
                return None
            lane = self.lanes[current]
            if lane.internal:
                outs = self.outgoing(current)
                if not outs:
                    return None
                current = outs[0][0]
                dist += self.lanes[current].length_m
                continue
            try:
                i = route.index(lane.edge_id)
            except ValueError:
                return None
            if i + 1 >= len(route):
                return None
            next_edge = route[i + 1]
            choice = self._connection_to(current, next_edge)
            lane_change = False
            stop_lane = current
            if choice is None:
                for other in self.lanes_of_edge(lane.edge_id):
                    choice = self._connection_to(other, next_edge)
                    if choice is not None:
                        stop_lane, lane_change = other, True
                        break
            if choice is None:
                return None
            to_lane, via, _direction, tls = choice
            if tls:
                link = next((l for l in self.signalized_links_from(stop_lane) if l.to_lane == to_lane), None)
                if link is not None:
                    heads = tuple(self.heads_of_group(link.group_id))
                    return NextStop(dist, stop_lane, self.stop_lines[stop_lane], link, heads, lane_change)
            if via and via in self.lanes:
                dist += self.lanes[via].length_m
            current = to_lane
            dist += self.lanes[current].length_m
        return None

    def _connection_to(self, lane_id: str, edge_id: str) -> Optional[tuple[str, str, str, str]]:
        for item in self.outgoing(lane_id):
            if self.lanes[item[0]].edge_id == edge_id:
                return item
        return None

    def route_lane_path(self, start_lane: str, route: Sequence[str]) -> list[str]:
        """A drivable lane sequence (internal lanes included) along ``route`` from ``start_lane``.

        On each edge it keeps the current lane when that lane connects to the next edge,
        otherwise it takes the connecting lane nearest in index (a lane change).
        """
        if start_lane not in self.lanes:
            raise NetworkError(f"lane '{start_lane}' is not in {self.net_file.name}", "use a lane id of the network")
        path = [start_lane]
        current = start_lane
        for nxt in list(route)[1:]:
            edge = self.lanes[current].edge_id
            choice = self._connection_to(current, nxt)
            if choice is None:
                idx = self.lanes[current].index
                options = sorted(self.lanes_of_edge(edge), key=lambda lid: abs(self.lanes[lid].index - idx))
                for other in options:
                    choice = self._connection_to(other, nxt)
                    if choice is not None:
                        path.append(other)
                        break
            if choice is None:
                raise NetworkError(f"route edge '{nxt}' is not reachable from edge '{edge}'", "give a connected route")
            to_lane, via, _d, _t = choice
            while via:
                path.append(via)
                outs = self.outgoing(via)
                via = outs[0][1] if outs and outs[0][1] else ""
            path.append(to_lane)
            current = to_lane
        return path

    def polyline(self, lane_ids: Iterable[str]) -> np.ndarray:
        """The concatenated centreline ``(N, 2)`` [m] of consecutive lanes (duplicate joints removed)."""
        pts: list[np.ndarray] = []
        for lid in lane_ids:
            shape = self.lanes[lid].shape
            if pts and np.allclose(pts[-1][-1], shape[0], atol=1e-6):
                shape = shape[1:]
            pts.append(shape)
        return np.vstack(pts) if pts else np.zeros((0, 2))

    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of all lanes [m]."""
        allp = np.vstack([l.shape for l in self.lanes.values()])
        return float(allp[:, 0].min()), float(allp[:, 1].min()), float(allp[:, 0].max()), float(allp[:, 1].max())


def lane_position(lane: Lane, x_m: float, y_m: float) -> tuple[float, float]:
    """Project (x, y) on a lane's centreline: ``(distance from the lane start, signed lateral offset, left positive)`` [m]."""
    best = (math.inf, 0.0, 0.0)
    acc = 0.0
    p = np.array([x_m, y_m])
    for a, b in zip(lane.shape[:-1], lane.shape[1:]):
        seg = b - a
        seg_len = float(np.hypot(*seg))
        if seg_len < 1e-9:
            continue
        t = float(np.clip(np.dot(p - a, seg) / seg_len**2, 0.0, 1.0))
        q = a + t * seg
        d = float(np.hypot(*(p - q)))
        if d < best[0]:
            cross = seg[0] * (p - a)[1] - seg[1] * (p - a)[0]
            best = (d, acc + t * seg_len, math.copysign(d, cross))
        acc += seg_len
    return best[1], best[2]
