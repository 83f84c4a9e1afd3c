"""The static world laid out from the HD map and the scene (pure numpy, no pybullet).

Roads, junctions, markings, stop lines, kerbs and sidewalks come from the lane shapes;
buildings and trees are placed procedurally (seeded) away from the roads; poles,
mast arms and signal heads come from the map's heads; static occluders from
``scene.yaml``. The result is a set of merged meshes, one per material, plus the
geometry of every signal lamp for emission and ground truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from tlsim.errors import SceneError
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.model import SignalHead
from tlsim.render import geometry as g
from tlsim.scenes.schema import Occluder

#: Albedo (sRGB display values, 0..1) per material.
MATERIALS: dict[str, tuple[float, float, float]] = {
    "ground": (0.34, 0.39, 0.26),
    "asphalt": (0.23, 0.23, 0.24),
    "junction": (0.25, 0.25, 0.26),
    "marking": (0.86, 0.86, 0.84),
    "sidewalk": (0.56, 0.55, 0.52),
    "kerb": (0.68, 0.67, 0.64),
    "building0": (0.63, 0.55, 0.47),
    "building1": (0.50, 0.51, 0.56),
    "building2": (0.72, 0.68, 0.60),
    "building3": (0.46, 0.38, 0.33),
    "building4": (0.60, 0.62, 0.64),
    "trunk": (0.30, 0.22, 0.15),
    "canopy": (0.20, 0.34, 0.15),
    "pole": (0.36, 0.37, 0.39),
    "housing": (0.07, 0.07, 0.07),
    "backplate": (0.02, 0.02, 0.02),
    "lens": (0.06, 0.06, 0.06),
    "sign": (0.10, 0.30, 0.68),
    "truck": (0.78, 0.78, 0.80),
    "cab": (0.55, 0.12, 0.10),
}

#: Vertical offsets of the red, yellow and green lamps from the housing centre [m].
LAMP_OFFSETS_M = (0.32, 0.0, -0.32)
LAMP_RADIUS_M = 0.11
SIDEWALK_WIDTH_M = 2.5
KERB_HEIGHT_M = 0.12


@dataclass(frozen=True)
class LampGeometry:
    """One lamp of a head: ``center (3,)`` [m], facing unit ``normal (3,)``, ``radius_m``; colour index 0/1/2 = R/Y/G."""

    head_id: str
    color_index: int
    center: np.ndarray
    normal: np.ndarray
    radius_m: float


@dataclass
class WorldLayout:
    """Everything static the renderer draws, and what ground truth needs of the heads."""

    meshes: dict[str, g.Mesh] = field(default_factory=dict)
    lamps: dict[str, list[LampGeometry]] = field(default_factory=dict)
    heads: dict[str, SignalHead] = field(default_factory=dict)
    bounds: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    counts: dict[str, int] = field(default_factory=dict)

    def mesh(self, material: str) -> g.Mesh:
        return self.meshes.setdefault(material, g.Mesh())


def build_layout(
    hdmap: HDMap, occluders: tuple[Occluder, ...] = (), seed: int = 0, buildings: bool = True, trees: bool = True
) -> WorldLayout:
    """Lay out the static world of ``hdmap``.

    Args:
        occluders: static occluders from ``scene.yaml``.
        seed: seed of the procedural buildings and trees.
    """
    rng = np.random.default_rng(seed)
    layout = WorldLayout()
    xmin, ymin, xmax, ymax = hdmap.bounds()
    layout.bounds = (xmin, ymin, xmax, ymax)
    margin = 300.0
    layout.mesh("ground").add(
        *g.flat_polygon(
            np.array(
                [
                    [xmin - margin, ymin - margin],
                    [xmax + margin, ymin - margin],
                    [xmax + margin, ymax + margin],
                    [xmin - margin, ymax + margin],
                ]
            ),
            0.0,
        )
    )
    _roads(hdmap, layout)
    _signals(hdmap, layout)
    road_pts = _road_points(hdmap)
    from scipy.spatial import cKDTree  # lazy: scipy.spatial costs 0.5 s to import and only world building needs it

    tree = cKDTree(road_pts)
    junctions = np.array([j.center for j in hdmap.junctions.values()]) if hdmap.junctions else np.zeros((0, 2))
    if buildings:
        _buildings(hdmap, layout, rng, tree)
    if trees:
        _trees(hdmap, layout, rng, tree, junctions)
    for occ in occluders:
        _occluder(hdmap, layout, occ)
    return layout


def _road_points(hdmap: HDMap) -> np.ndarray:
    pts = []
    for lane in hdmap.lanes.values():
        shape = lane.shape
        seg = np.linalg.norm(np.diff(shape, axis=0), axis=1)
        s = np.concatenate([[0], np.cumsum(seg)])
        ts = np.arange(0, s[-1] + 1e-9, 2.0)
        pts.append(np.stack([np.interp(ts, s, shape[:, 0]), np.interp(ts, s, shape[:, 1])], axis=1))
    for j in hdmap.junctions.values():
        pts.append(j.shape)
    return np.vstack(pts)


def _roads(hdmap: HDMap, layout: WorldLayout) -> None:
    edges: dict[str, list] = {}
    for lane in hdmap.lanes.values():
        if not lane.internal:
            edges.setdefault(lane.edge_id, []).append(lane)
    for junction in hdmap.junctions.values():
        if len(junction.shape) >= 3:
            layout.mesh("junction").add(*g.flat_polygon(junction.shape, 0.015))
    for lanes in edges.values():
        lanes.sort(key=lambda l: l.index)
        for lane in lanes:
            half = 0.5 * lane.width_m
            layout.mesh("asphalt").add(*g.strip(lane.shape, half, -half, 0.02))
        # Lane boundaries: dashed between lanes of one edge, solid at the outer edges.
        for a in lanes[:-1]:
            line = g.offset_polyline(a.shape, 0.5 * a.width_m)
            for piece in g.dashes(line, 3.0, 6.0):
                layout.mesh("marking").add(*g.strip(piece, 0.06, -0.06, 0.03))
        right = lanes[0]
        edge_line = g.offset_polyline(right.shape, -0.5 * right.width_m + 0.25)
        layout.mesh("marking").add(*g.strip(edge_line, 0.06, -0.06, 0.03))
        left = lanes[-1]
        centre = g.offset_polyline(left.shape, 0.5 * left.width_m - 0.1)
        layout.mesh("marking").add(*g.strip(centre, 0.06, -0.06, 0.03))
        # Kerb and sidewalk on the right of the edge (right-hand traffic).
        kerb_in = -0.5 * right.width_m
        layout.mesh("kerb").add(*g.strip(right.shape, kerb_in, kerb_in - 0.25, KERB_HEIGHT_M))
        layout.mesh("sidewalk").add(
            *g.strip(right.shape, kerb_in - 0.25, kerb_in - 0.25 - SIDEWALK_WIDTH_M, KERB_HEIGHT_M)
        )
    for stop in hdmap.stop_lines.values():
        h = stop.heading_rad
        back = np.array([math.cos(h), math.sin(h)]) * 0.4
        left, right = np.array(stop.left), np.array(stop.right)
        poly = np.array([right - back, right, left, left - back])
        layout.mesh("marking").add(*g.flat_polygon(poly, 0.035))


def head_lamps(head: SignalHead) -> list[LampGeometry]:
    """The three lamps of a head (red top), on its front face."""
    fwd = np.array([math.cos(head.yaw_rad), math.sin(head.yaw_rad), 0.0])
    centre = np.array(head.position)
    out = []
    for k, dz in enumerate(LAMP_OFFSETS_M):
        c = centre + fwd * (0.5 * head.depth_m + 0.012) + np.array([0.0, 0.0, dz])
        out.append(LampGeometry(head.id, k, c, fwd, LAMP_RADIUS_M))
    return out


def _disc(center: np.ndarray, normal: np.ndarray, radius: float, sides: int = 10) -> tuple[np.ndarray, np.ndarray]:
    side = np.array([-normal[1], normal[0], 0.0])
    up = np.array([0.0, 0.0, 1.0])
    ang = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    ring = center + radius * (np.cos(ang)[:, None] * side + np.sin(ang)[:, None] * up)
    verts = np.vstack([center, ring])
    tris = [(0, 1 + (k + 1) % sides, 1 + k) for k in range(sides)] + [
        (0, 1 + k, 1 + (k + 1) % sides) for k in range(sides)
    ]
    return verts, np.array(tris)


def _signals(hdmap: HDMap, layout: WorldLayout) -> None:
    poles_done: set[tuple[float, float]] = set()
    for head in hdmap.heads:
        layout.heads[head.id] = head
        pos = np.array(head.position)
        layout.mesh("housing").add(*g.box(pos, np.array([head.depth_m, head.width_m, head.height_m]), head.yaw_rad))
        fwd = np.array([math.cos(head.yaw_rad), math.sin(head.yaw_rad), 0.0])
        layout.mesh("backplate").add(
            *g.box(
                pos - fwd * (0.5 * head.depth_m + 0.01),
                np.array([0.02, head.width_m + 0.3, head.height_m + 0.3]),
                head.yaw_rad,
            )
        )
        lamps = head_lamps(head)
        layout.lamps[head.id] = lamps
        for lamp in lamps:
            layout.mesh("lens").add(*_disc(lamp.center, lamp.normal, lamp.radius_m))
        mount = np.array([head.mount[0], head.mount[1], 0.0])
        key = (round(head.mount[0], 1), round(head.mount[1], 1))
        top = pos[2] + 0.5 * head.height_m + 0.3
        if head.placement == "mast_arm":
            if key not in poles_done:
                layout.mesh("pole").add(*g.cylinder(mount, 0.14, top + 0.4))
            layout.mesh("pole").add(
                *g.segment_box(np.array([mount[0], mount[1], top]), np.array([pos[0], pos[1], top]), 0.14, 0.14)
            )
            layout.mesh("pole").add(*g.box(np.array([pos[0], pos[1], top - 0.15]), np.array([0.06, 0.06, 0.3])))
        else:
            if key not in poles_done:
                layout.mesh("pole").add(*g.cylinder(mount, 0.07, top))
            if np.hypot(*(pos[:2] - mount[:2])) > 0.05:
                layout.mesh("pole").add(*g.segment_box(np.array([mount[0], mount[1], pos[2]]), pos, 0.06, 0.06))
        poles_done.add(key)
    layout.counts["heads"] = len(hdmap.heads)


def _buildings(hdmap: HDMap, layout: WorldLayout, rng: np.random.Generator, tree) -> None:
    placed: list[np.ndarray] = []
    count = 0
    for lane in hdmap.lanes.values():
        if lane.internal or lane.index != 0 or lane.length_m < 40:
            continue
        walk = _LaneWalk(lane.shape)
        s = float(rng.uniform(10, 30))
        while s < lane.length_m - 15:
            p, d = walk.at(s)
            right = np.array([d[1], -d[0]])
            length = float(rng.uniform(10, 24))
            depth = float(rng.uniform(8, 16))
            height = float(rng.uniform(6, 24))
            setback = 0.5 * lane.width_m + 0.25 + SIDEWALK_WIDTH_M + float(rng.uniform(3, 10)) + 0.5 * depth
            c = p + right * setback
            yaw = math.atan2(d[1], d[0])
            corners = c + np.array(
                [[sx * 0.5 * length, sy * 0.5 * depth] for sx in (-1, 1) for sy in (-1, 1)]
            ) @ np.array([[math.cos(yaw), math.sin(yaw)], [-math.sin(yaw), math.cos(yaw)]])
            probe = np.vstack([corners, c, 0.5 * (corners[0] + corners[3]), 0.5 * (corners[1] + corners[2])])
            clear = np.min(tree.query(probe)[0]) > 4.0
            free = all(np.hypot(*(c - q)) > 0.6 * (length + 10) for q in placed)
            if clear and free:
                mat = f"building{int(rng.integers(5))}"
                layout.mesh(mat).add(
                    *g.box(np.array([c[0], c[1], 0.5 * height]), np.array([length, depth, height]), yaw)
                )
                placed.append(c)
                count += 1
            s += length + float(rng.uniform(4, 20))
    layout.counts["buildings"] = count


class _LaneWalk:
    """Points along a lane centreline by arclength."""

    def __init__(self, shape: np.ndarray) -> None:
        self.shape = shape
        self.seg = np.linalg.norm(np.diff(shape, axis=0), axis=1)
        self.s_cum = np.concatenate([[0], np.cumsum(self.seg)])

    def at(self, s: float) -> tuple[np.ndarray, np.ndarray]:
        """``(point (2,), unit direction (2,))`` at arclength ``s`` [m]."""
        i = int(np.clip(np.searchsorted(self.s_cum, s) - 1, 0, len(self.seg) - 1))
        d = (self.shape[i + 1] - self.shape[i]) / max(self.seg[i], 1e-9)
        return self.shape[i] + d * (s - self.s_cum[i]), d


def _tree(layout: WorldLayout, x: float, y: float, height: float, radius: float) -> None:
    trunk_h = 0.45 * height
    layout.mesh("trunk").add(*g.cylinder(np.array([x, y, 0.0]), 0.18, trunk_h + 0.5, sides=6))
    layout.mesh("canopy").add(
        *g.ellipsoid(
            np.array([x, y, trunk_h + 0.55 * (height - trunk_h)]), np.array([radius, radius, 0.6 * (height - trunk_h)])
        )
    )


def _trees(hdmap: HDMap, layout: WorldLayout, rng: np.random.Generator, tree, junctions: np.ndarray) -> None:
    count = 0
    for lane in hdmap.lanes.values():
        if lane.internal or lane.index != 0 or lane.length_m < 40:
            continue
        walk = _LaneWalk(lane.shape)
        for s in np.arange(float(rng.uniform(5, 20)), lane.length_m - 5, 18.0):
            if rng.random() > 0.35:
                continue
            p, d = walk.at(s)
            right = np.array([d[1], -d[0]])
            c = p + right * (0.5 * lane.width_m + 0.25 + SIDEWALK_WIDTH_M + 1.5)
            if len(junctions) and np.min(np.hypot(*(junctions - c).T)) < 35.0:
                continue
            if tree.query(c)[0] < 2.5:
                continue
            _tree(layout, c[0], c[1], float(rng.uniform(6, 11)), float(rng.uniform(2.0, 3.5)))
            count += 1
    layout.counts["trees"] = count


def occluder_pose(hdmap: HDMap, occ: Occluder) -> tuple[float, float, float]:
    """World ``(x, y, yaw)`` of an occluder placed along its lane."""
    if occ.lane not in hdmap.lanes:
        raise SceneError(f"occluder lane '{occ.lane}' is not in the network", "use a lane id of the scene's network")
    walk = _LaneWalk(hdmap.lanes[occ.lane].shape)
    p, d = walk.at(float(np.clip(occ.pos_m, 0, walk.s_cum[-1])))
    p = p + np.array([-d[1], d[0]]) * occ.lateral_m
    return float(p[0]), float(p[1]), math.atan2(d[1], d[0])


def _occluder(hdmap: HDMap, layout: WorldLayout, occ: Occluder) -> None:
    x, y, yaw = occluder_pose(hdmap, occ)
    if occ.kind == "tree":
        _tree(layout, x, y, occ.height_m or 9.0, 0.5 * (occ.width_m or 6.0))
    elif occ.kind == "sign":
        h = occ.height_m or 3.2
        w = occ.width_m or 1.8
        layout.mesh("pole").add(*g.cylinder(np.array([x, y, 0.0]), 0.05, h))
        layout.mesh("sign").add(*g.box(np.array([x, y, h - 0.6]), np.array([0.05, w, 1.2]), yaw))
    else:
        length, width, height = occ.length_m or 12.0, occ.width_m or 2.5, occ.height_m or 3.8
        layout.mesh("truck").add(
            *g.box(np.array([x, y, 0.5 + 0.5 * (height - 0.5)]), np.array([length - 2.5, width, height - 0.5]), yaw)
        )
        cab = np.array([x, y]) + np.array([math.cos(yaw), math.sin(yaw)]) * (0.5 * length - 1.2)
        layout.mesh("cab").add(*g.box(np.array([cab[0], cab[1], 1.6]), np.array([2.3, width, 2.9]), yaw))
    layout.counts[occ.kind] = layout.counts.get(occ.kind, 0) + 1
