"""Seeded choice of an ego route through a signalized junction, for networks given by path."""

from __future__ import annotations

import numpy as np

from tlsim.errors import NetworkError
from tlsim.hdmap.map import HDMap
from tlsim.scenes.schema import EgoRoute


def auto_ego_route(hdmap: HDMap, seed: int, approach_m: float = 200.0, depart_s: float = 0.0) -> EgoRoute:
    """Pick a car-legal route that crosses one signalized stop line.

    A signalized link is drawn with ``seed``; the route starts up to ``approach_m``
    upstream of its stop line (walking back through predecessor lanes) and continues
    one edge past the junction where the network allows.

    Raises:
        NetworkError: no signalized connection is usable by passenger cars.
    """
    rng = np.random.default_rng(seed)
    candidates = [l for l in hdmap.links if hdmap.lanes[l.from_lane].allows_cars and hdmap.lanes[l.to_lane].allows_cars]
    if not candidates:
        raise NetworkError(
            f"{hdmap.net_file.name}: no signalized connection is open to passenger cars",
            "give the ego route in a scene.yaml, or use a network with signalized roads",
        )
    link = candidates[int(rng.integers(len(candidates)))]
    predecessors: dict[str, list[str]] = {}
    for lane_id in hdmap.lanes:
        for to_lane, _via, direction, _t in hdmap.outgoing(lane_id):
            if direction in ("t", "T"):  # never start with a U-turn
                continue
            if not hdmap.lanes[lane_id].internal and hdmap.lanes[lane_id].allows_cars:
                predecessors.setdefault(to_lane, []).append(lane_id)
    # Walk upstream until the approach is long enough.
    lanes = [link.from_lane]
    total = hdmap.lanes[link.from_lane].length_m
    while total < approach_m:
        prev = [p for p in predecessors.get(lanes[0], []) if p not in lanes]
        if not prev:
            break
        lanes.insert(0, sorted(prev)[0])
        total += hdmap.lanes[lanes[0]].length_m
    start = lanes[0]
    # Leave room on the first lane: SUMO cannot insert a car that must brake at once.
    depart_pos = max(0.0, min(hdmap.lanes[start].length_m - 25.0, total - approach_m))
    edges = [hdmap.lanes[l].edge_id for l in lanes] + [hdmap.lanes[link.to_lane].edge_id]
    onward = [
        o for o in hdmap.outgoing(link.to_lane) if hdmap.lanes[o[0]].allows_cars and not hdmap.lanes[o[0]].internal
    ]
    if onward:
        edges.append(hdmap.lanes[sorted(onward)[0][0]].edge_id)
    # SUMO refuses a departure faster than it could brake for slower lanes ahead.
    speed = 0.8 * min([13.89] + [hdmap.lanes[l].speed_mps for l in lanes])
    return EgoRoute(
        start_lane=start,
        end_edge=edges[-1],
        via_edges=tuple(edges[1:-1]),
        depart_s=depart_s,
        depart_pos_m=round(depart_pos, 2),
        depart_speed_mps=round(speed, 2),
    )
