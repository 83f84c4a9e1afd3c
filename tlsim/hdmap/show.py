"""Draw an HD map: lanes, stop lines, signal heads and the lane -> head associations."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import numpy as np

from tlsim.hdmap.map import HDMap

_GROUP_COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"]


def draw_map(hdmap: HDMap, out: Path, title: str = "", focus_m: Optional[float] = None, dpi: int = 150) -> Path:
    """Render the map to a PNG (written atomically).

    Lanes are grey bands at their true width, stop lines red, heads triangles pointing the way
    they face (colour = signal group within the approach, outline = arrow heads), and thin lines
    join each stop line to the heads that govern it.

    Args:
        focus_m: if set, crop to this half-size [m] around the first signalized junction.
    """
    import matplotlib  # lazy: matplotlib costs 0.3 s or more to import; only drawing a map needs it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: see above (and after the backend is chosen)

    fig, ax = plt.subplots(figsize=(10, 10))
    ax.set_facecolor("#f4f4f0")
    _draw_roads(ax, hdmap)
    _draw_stop_lines_and_links(ax, hdmap)
    xmin, ymin, xmax, ymax = hdmap.bounds()
    span = 2.0 * focus_m if focus_m is not None else max(xmax - xmin, ymax - ymin, 1.0)
    _draw_heads(ax, hdmap, size_m=span / 120)  # a constant size on the page, whatever the crop
    if focus_m is not None and hdmap.links:
        tls = hdmap.links[0].tls_id
        pts = np.array([h.position[:2] for h in hdmap.heads if h.tls_id == tls])
        cx, cy = pts.mean(axis=0)
        ax.set_xlim(cx - focus_m, cx + focus_m)
        ax.set_ylim(cy - focus_m, cy + focus_m)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    n_tls = len(hdmap.tls_ids)
    ax.set_title(
        title
        or f"{hdmap.net_file.name}: {n_tls} signals, {len(hdmap.links)} links, "
        f"{len(hdmap.groups)} groups, {len(hdmap.heads)} heads"
    )
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.tmp.png")
    fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    tmp.replace(out)
    return out


def _draw_roads(ax, hdmap: HDMap) -> None:
    """Junction areas, lanes as bands at their true width, and internal lanes as thin centrelines."""
    from matplotlib.patches import Polygon  # lazy: see draw_map

    for junction in hdmap.junctions.values():
        if len(junction.shape) >= 3:
            ax.add_patch(Polygon(junction.shape, closed=True, fc="#c9c9c9", ec="none", zorder=1))
    for lane in hdmap.lanes.values():
        if lane.internal:
            ax.plot(lane.shape[:, 0], lane.shape[:, 1], color="#8090b0", lw=0.4, zorder=3)
        else:
            ax.add_patch(
                Polygon(
                    lane_band(lane.shape, lane.width_m),
                    closed=True,
                    lw=0.2,
                    ec="white",
                    fc="#9a9a9a" if lane.allows_cars else "#c8b98a",
                    zorder=2,
                )
            )


def _draw_stop_lines_and_links(ax, hdmap: HDMap) -> None:
    """Stop lines, and a thin line from each to every head of the signal groups that govern it."""
    from matplotlib.collections import LineCollection  # lazy: see draw_map

    stops = [(s.left, s.right) for s in hdmap.stop_lines.values()]
    ax.add_collection(LineCollection(stops, colors="#e00000", linewidths=1.5, zorder=4))
    assoc = []
    for link in hdmap.links:
        stop = hdmap.stop_lines.get(link.from_lane)
        if stop is None:
            continue
        for head in hdmap.heads_of_group(link.group_id):
            assoc.append((stop.center, head.position[:2]))
    ax.add_collection(LineCollection(assoc, colors="#3050a0", linewidths=0.4, alpha=0.5, zorder=5))


def _draw_heads(ax, hdmap: HDMap, size_m: float) -> None:
    """Each head as a triangle of ``size_m`` [m] pointing the way it faces, mast-arm heads with their arm."""
    from matplotlib.patches import Polygon  # lazy: see draw_map

    for head in hdmap.heads:
        k = int(head.group_id.rsplit("/", 1)[1])
        x, y = head.position[:2]
        c, s = math.cos(head.yaw_rad), math.sin(head.yaw_rad)
        tri = np.array(
            [
                [x + c * size_m, y + s * size_m],
                [x - c * size_m * 0.6 - s * size_m * 0.6, y - s * size_m * 0.6 + c * size_m * 0.6],
                [x - c * size_m * 0.6 + s * size_m * 0.6, y - s * size_m * 0.6 - c * size_m * 0.6],
            ]
        )
        ax.add_patch(
            Polygon(
                tri,
                closed=True,
                fc=_GROUP_COLORS[k % len(_GROUP_COLORS)],
                ec="black" if head.arrow != "none" else "none",
                lw=0.8,
                zorder=6,
            )
        )
        if head.placement == "mast_arm":
            ax.plot([head.mount[0], x], [head.mount[1], y], color="#404040", lw=0.8, zorder=5)


def lane_band(shape: np.ndarray, width_m: float) -> np.ndarray:
    """Outline ``(2N, 2)`` of a lane: its centreline offset by half the width on both sides [m]."""
    seg = np.diff(shape, axis=0)
    seg /= np.maximum(np.linalg.norm(seg, axis=1, keepdims=True), 1e-9)
    normals = np.vstack([seg[:1], seg[:-1] + seg[1:], seg[-1:]])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-9)
    normals = np.stack([-normals[:, 1], normals[:, 0]], axis=1) * (0.5 * width_m)
    return np.vstack([shape + normals, (shape - normals)[::-1]])
