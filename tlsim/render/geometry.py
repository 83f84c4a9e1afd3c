"""Triangle-mesh builders for the static world (pure numpy, no pybullet).

Static geometry is merged into one mesh per material so the renderer draws a few
large meshes instead of thousands of small bodies. All coordinates are world
metres (ENU, z up).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Mesh:
    """An indexed triangle mesh: ``vertices (N, 3)`` [m] and ``indices (M, 3)``."""

    vertices: list = field(default_factory=list)
    indices: list = field(default_factory=list)
    _count: int = 0

    def add(self, verts: np.ndarray, tris: np.ndarray) -> None:
        """Append a part; ``tris`` index into ``verts``."""
        verts = np.asarray(verts, dtype=float).reshape(-1, 3)
        tris = np.asarray(tris, dtype=int).reshape(-1, 3)
        if not len(verts) or not len(tris):
            return
        self.vertices.append(verts)
        self.indices.append(tris + self._count)
        self._count += len(verts)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.vertices:
            return np.zeros((0, 3)), np.zeros((0, 3), dtype=int)
        return np.vstack(self.vertices), np.vstack(self.indices)

    @property
    def empty(self) -> bool:
        return self._count == 0


def offset_polyline(shape: np.ndarray, offset_m: float) -> np.ndarray:
    """The polyline ``(N, 2)`` shifted sideways by ``offset_m`` (left positive), mitred at joints."""
    shape = np.asarray(shape, dtype=float)
    seg = np.diff(shape, axis=0)
    seg /= np.maximum(np.linalg.norm(seg, axis=1, keepdims=True), 1e-9)
    normals = np.stack([-seg[:, 1], seg[:, 0]], axis=1)
    out = np.empty_like(shape)
    out[0] = shape[0] + normals[0] * offset_m
    out[-1] = shape[-1] + normals[-1] * offset_m
    for i in range(1, len(shape) - 1):
        n = normals[i - 1] + normals[i]
        norm = np.linalg.norm(n)
        if norm < 1e-6:
            n = normals[i]
            scale = 1.0
        else:
            n = n / norm
            scale = 1.0 / max(0.3, float(np.dot(n, normals[i])))
        out[i] = shape[i] + n * offset_m * scale
    return out


def strip(shape: np.ndarray, left_m: float, right_m: float, z_m: float) -> tuple[np.ndarray, np.ndarray]:
    """A flat ribbon along ``shape`` between lateral offsets ``right_m < left_m``, at height ``z_m``."""
    a = offset_polyline(shape, left_m)
    b = offset_polyline(shape, right_m)
    n = len(shape)
    verts = np.zeros((2 * n, 3))
    verts[0::2, :2] = a
    verts[1::2, :2] = b
    verts[:, 2] = z_m
    tris = []
    for i in range(n - 1):
        p, q, r, s = 2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3
        tris += [(p, q, r), (r, q, s)]
    return verts, np.array(tris)


def dashes(shape: np.ndarray, dash_m: float, gap_m: float) -> list[np.ndarray]:
    """Split a polyline into dash pieces of ``dash_m`` separated by ``gap_m``."""
    shape = np.asarray(shape, dtype=float)
    seg_len = np.linalg.norm(np.diff(shape, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg_len)])
    total = s[-1]
    out = []
    start = 0.0
    while start < total:
        end = min(total, start + dash_m)
        ts = np.concatenate([[start], s[(s > start) & (s < end)], [end]])
        pts = np.stack([np.interp(ts, s, shape[:, 0]), np.interp(ts, s, shape[:, 1])], axis=1)
        if end - start > 0.2:
            out.append(pts)
        start = end + gap_m
    return out


def triangulate_polygon(poly: np.ndarray) -> np.ndarray:
    """Ear-clipping triangulation of a simple polygon ``(N, 2)``; returns ``(N-2, 3)`` indices."""
    pts = np.asarray(poly, dtype=float)
    if len(pts) >= 2 and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    n = len(pts)
    if n < 3:
        return np.zeros((0, 3), dtype=int)
    area = 0.5 * np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
    order = list(range(n)) if area > 0 else list(range(n))[::-1]
    tris = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(order) > 3 and guard < 10 * n:
        guard += 1
        m = len(order)
        for k in range(m):
            i0, i1, i2 = order[k - 1], order[k], order[(k + 1) % m]
            a, b, c = pts[i0], pts[i1], pts[i2]
            if cross(a, b, c) <= 1e-12:
                continue
            inside = False
            for j in order:
                if j in (i0, i1, i2):
                    continue
                p = pts[j]
                if cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0:
                    inside = True
                    break
            if not inside:
                tris.append((i0, i1, i2))
                order.pop(k)
                break
        else:
            break  # degenerate: fall back to a fan for the rest
    if len(order) >= 3:
        for k in range(1, len(order) - 1):
            tris.append((order[0], order[k], order[k + 1]))
    return np.array(tris, dtype=int)


def flat_polygon(poly: np.ndarray, z_m: float) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(poly, dtype=float)
    if len(pts) >= 2 and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    verts = np.column_stack([pts, np.full(len(pts), z_m)])
    return verts, triangulate_polygon(pts)


def box(center: np.ndarray, size: np.ndarray, yaw_rad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """An oriented box: ``center (3,)`` [m], ``size (3,)`` = (length along yaw, width, height) [m]."""
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    hx, hy, hz = 0.5 * np.asarray(size, dtype=float)
    local = np.array([[x, y, z] for z in (-hz, hz) for y in (-hy, hy) for x in (-hx, hx)])
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    verts = local @ rot.T + np.asarray(center, dtype=float)
    faces = [
        (0, 2, 1),
        (1, 2, 3),
        (4, 5, 6),
        (5, 7, 6),
        (0, 1, 4),
        (1, 5, 4),
        (2, 6, 3),
        (3, 6, 7),
        (0, 4, 2),
        (2, 4, 6),
        (1, 3, 5),
        (3, 7, 5),
    ]
    return verts, np.array(faces)


def segment_box(p0: np.ndarray, p1: np.ndarray, width_m: float, height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """A box spanning from ``p0`` to ``p1`` (3D points [m]) with the given cross-section [m]."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    d = p1 - p0
    length = float(np.hypot(d[0], d[1]))
    yaw = math.atan2(d[1], d[0])
    return box(0.5 * (p0 + p1), np.array([max(length, 1e-3), width_m, height_m]), yaw)


def cylinder(base: np.ndarray, radius_m: float, height_m: float, sides: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """A vertical prism approximating a cylinder standing on ``base (3,)``."""
    base = np.asarray(base, dtype=float)
    ang = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    ring = np.stack([np.cos(ang) * radius_m, np.sin(ang) * radius_m], axis=1)
    bottom = np.column_stack([ring + base[:2], np.full(sides, base[2])])
    top = np.column_stack([ring + base[:2], np.full(sides, base[2] + height_m)])
    verts = np.vstack([bottom, top, [[base[0], base[1], base[2] + height_m]]])
    tris = []
    for i in range(sides):
        j = (i + 1) % sides
        tris += [(i, j, sides + i), (j, sides + j, sides + i), (sides + i, sides + j, 2 * sides)]
    return verts, np.array(tris)


def ellipsoid(center: np.ndarray, radii: np.ndarray, rings: int = 5, sectors: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """A low-poly ellipsoid (tree canopy)."""
    center = np.asarray(center, dtype=float)
    radii = np.asarray(radii, dtype=float)
    verts = [[0.0, 0.0, 1.0]]
    for r in range(1, rings):
        phi = math.pi * r / rings
        for k in range(sectors):
            th = 2 * math.pi * k / sectors
            verts.append([math.sin(phi) * math.cos(th), math.sin(phi) * math.sin(th), math.cos(phi)])
    verts.append([0.0, 0.0, -1.0])
    verts = np.array(verts) * radii + center
    tris = []
    for k in range(sectors):
        tris.append((0, 1 + k, 1 + (k + 1) % sectors))
    for r in range(rings - 2):
        a0, b0 = 1 + r * sectors, 1 + (r + 1) * sectors
        for k in range(sectors):
            k1 = (k + 1) % sectors
            tris += [(a0 + k, b0 + k, a0 + k1), (a0 + k1, b0 + k, b0 + k1)]
    last = len(verts) - 1
    base = 1 + (rings - 2) * sectors
    for k in range(sectors):
        tris.append((base + k, last, base + (k + 1) % sectors))
    return verts, np.array(tris)
