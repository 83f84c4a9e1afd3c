"""HD-map data: lanes, stop lines, junctions, signalized links, signal groups and heads.

Coordinates are SUMO network coordinates: metres, x east, y north, z up.
Headings are radians counter-clockwise from +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal, Optional

import numpy as np

from tlsim.signals import SignalState


@dataclass(frozen=True)
class Lane:
    """A lane (normal or junction-internal).

    Attributes:
        id: SUMO lane id (``EDGE_INDEX``; internal lanes start with ``:``).
        edge_id: the edge it belongs to.
        index: lane index on the edge (0 = rightmost).
        shape: centreline polyline, shape ``(N, 2)`` [m].
        width_m, length_m, speed_mps: geometry and speed limit.
        allows_cars: passenger cars may use it.
        internal: the lane lies inside a junction.
    """

    id: str
    edge_id: str
    index: int
    shape: np.ndarray
    width_m: float
    length_m: float
    speed_mps: float
    allows_cars: bool
    internal: bool

    def heading_at_end(self) -> float:
        """Heading of the last shape segment [rad]."""
        (x0, y0), (x1, y1) = self.shape[-2], self.shape[-1]
        return math.atan2(y1 - y0, x1 - x0)

    def heading_at_start(self) -> float:
        """Heading of the first shape segment [rad]."""
        (x0, y0), (x1, y1) = self.shape[0], self.shape[1]
        return math.atan2(y1 - y0, x1 - x0)


@dataclass(frozen=True)
class StopLine:
    """The stop line at the end of a signalized lane.

    Attributes:
        lane_id: the lane it ends.
        center: mid point on the lane centreline ``(x, y)`` [m].
        left, right: end points across the lane [m].
        heading_rad: direction of travel across the line.
    """

    lane_id: str
    center: tuple[float, float]
    left: tuple[float, float]
    right: tuple[float, float]
    heading_rad: float


@dataclass(frozen=True)
class Junction:
    """A junction: id, SUMO type and outline polygon ``(N, 2)`` [m]."""

    id: str
    type: str
    center: tuple[float, float]
    shape: np.ndarray


@dataclass(frozen=True)
class Link:
    """A signalized connection: from lane -> to lane, controlled by ``tls_id`` at ``index``.

    Attributes:
        direction: SUMO's ``dir``: ``s`` straight, ``l``/``L`` left, ``r``/``R`` right, ``t`` turn.
        group_id: the signal group it belongs to.
    """

    tls_id: str
    index: int
    from_lane: str
    to_lane: str
    via_lane: str
    direction: str
    group_id: str


Arrow = Literal["none", "left", "right"]


@dataclass(frozen=True)
class SignalGroup:
    """Links of one approach that always show the same state (one set of lamps).

    Attributes:
        id: ``TLS/APPROACH_EDGE/k``.
        tls_id, approach_edge: where it is.
        link_indices: the links it drives; ``link_indices[0]`` is the representative.
        lanes: the approach lanes it serves.
        arrow: ``left``/``right`` when it is a protected-turn group with arrow lamps.
        transitions: the state changes its programs make, ``(from, to)`` pairs of
            :class:`~tlsim.signals.SignalState` (phase to next phase, cyclic, over every program
            the map was built from); empty when the map has no program for it.
        yellow_s: the shortest YELLOW its programs show [s] (consecutive yellow phases add up);
            ``None`` when they show none or the map has no program.
    """

    id: str
    tls_id: str
    approach_edge: str
    link_indices: tuple[int, ...]
    lanes: tuple[str, ...]
    arrow: Arrow
    transitions: frozenset = frozenset()
    yellow_s: Optional[float] = None


@dataclass(frozen=True)
class SignalHead:
    """One physical signal head: housing with 3 vertical lamps (red top), facing its approach.

    Attributes:
        id: ``GROUP_ID#n``.
        group_id, tls_id: what drives it.
        link_index: the representative link whose state it shows.
        position: centre of the housing ``(x, y, z)`` [m], z above the road.
        yaw_rad: direction the lamps face (towards approaching traffic).
        placement: ``far_side_pole``, ``near_side_pole`` or ``mast_arm``.
        mount: foot of the pole ``(x, y)`` [m] (for a mast arm: the pole at the road edge).
        arrow: lamp shape (``none`` = full discs).
        width_m, height_m, depth_m: housing size.
    """

    id: str
    group_id: str
    tls_id: str
    link_index: int
    position: tuple[float, float, float]
    yaw_rad: float
    placement: str
    mount: tuple[float, float]
    arrow: Arrow
    width_m: float = 0.35
    height_m: float = 1.0
    depth_m: float = 0.3

    def state(self, tls_state: str) -> SignalState:
        """The state this head shows, given its traffic light's SUMO state string."""
        return SignalState.from_sumo(tls_state[self.link_index])

    def corners(self) -> np.ndarray:
        """The 8 corners of the housing box ``(8, 3)`` [m] (for 2D ground-truth boxes)."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        fwd = np.array([c, s, 0.0])
        side = np.array([-s, c, 0.0])
        up = np.array([0.0, 0.0, 1.0])
        p = np.array(self.position)
        out = []
        for a in (-0.5, 0.5):
            for b in (-0.5, 0.5):
                for d in (-0.5, 0.5):
                    out.append(p + a * self.depth_m * fwd + b * self.width_m * side + d * self.height_m * up)
        return np.array(out)


@dataclass(frozen=True)
class NextStop:
    """The next stop line along a route, from :meth:`HDMap.next_stop`.

    Attributes:
        distance_m: from the query position to the stop line, along the lanes [m].
        lane_id: the approach lane that ends at the stop line (the lane that connects to the route).
        stop_line: its geometry.
        link: the signalized connection the route takes.
        heads: the heads that govern it.
        lane_change_needed: the query lane does not connect to the route; ``lane_id`` does.
    """

    distance_m: float
    lane_id: str
    stop_line: StopLine
    link: Link
    heads: tuple[SignalHead, ...]
    lane_change_needed: bool = False


@dataclass
class MapIndex:
    """Lookup tables filled by the builder (kept separate so :class:`HDMap` stays readable)."""

    links_by_from_lane: dict[str, list[Link]] = field(default_factory=dict)
    link_by_key: dict[tuple[str, int], list[Link]] = field(default_factory=dict)
    heads_by_group: dict[str, list[SignalHead]] = field(default_factory=dict)
    outgoing: dict[str, list[tuple[str, str, str, str]]] = field(default_factory=dict)  # lane -> (to, via, dir, tls)
    edge_lanes: dict[str, list[str]] = field(default_factory=dict)
