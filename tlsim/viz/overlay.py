"""Fig. 2-style overlay on a camera frame, plus a top-down panel.

Camera view: detections boxed in their state's colour (the selected one thicker), the projected
map point of each governing head as an orange cross with its threshold circle, and the chosen
state beside the ground-truth state. Top-down panel (ego heading up, 1 px = 0.4 m): lanes,
traffic, the ego, and stop lines coloured by their true state.
"""

from __future__ import annotations

import math
import os

import cv2
import numpy as np

from tlsim.errors import TlsimError
from tlsim.signals import SignalState

STATE_BGR = {
    SignalState.RED: (40, 40, 235),
    SignalState.RED_YELLOW: (0, 140, 255),
    SignalState.YELLOW: (0, 215, 255),
    SignalState.GREEN: (60, 220, 60),
    SignalState.OFF: (150, 150, 150),
    SignalState.UNKNOWN: (230, 230, 230),
}
ORANGE = (0, 140, 255)
PANEL_W = 260
M_PER_PX = 0.4


def _state_name(state) -> str:
    return "none" if state is None else state.name


def camera_overlay(image_rgb: np.ndarray, record) -> np.ndarray:
    """BGR camera frame with detections, crosses, circles and the selected vs true state."""
    img = cv2.cvtColor(image_rgb, cv2.COLOR_RGB2BGR)
    sel = record.selected
    for det in record.detections:
        u0, v0, u1, v1 = [int(round(c)) for c in det.box]
        thick = 2 if sel.chosen is det else 1
        cv2.rectangle(img, (u0 - 1, v0 - 1), (u1 + 1, v1 + 1), STATE_BGR[det.state], thick)
    for p in sel.projections:
        u, v = int(round(p.uv[0])), int(round(p.uv[1]))
        cv2.drawMarker(img, (u, v), ORANGE, cv2.MARKER_CROSS, 10, 2)
        cv2.circle(img, (u, v), int(round(p.radius_px)), ORANGE, 1, cv2.LINE_AA)
    truth = record.true_state
    text = f"selected {_state_name(sel.state)} ({sel.confidence:.2f}, {min(sel.age_s, 99):.1f}s)   truth {_state_name(truth)}"
    color = STATE_BGR.get(sel.state, (255, 255, 255))
    cv2.rectangle(img, (0, 0), (img.shape[1], 22), (0, 0, 0), -1)
    cv2.putText(img, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, color, 1, cv2.LINE_AA)
    d = "-" if record.stop_distance_m is None else f"{record.stop_distance_m:.1f} m"
    cv2.putText(
        img,
        f"t={record.t_s:.1f}s  v={record.speed_mps:.1f} m/s  a={record.accel_mps2:+.1f}  stop line {d}",
        (6, img.shape[0] - 8),
        cv2.FONT_HERSHEY_SIMPLEX,
        0.45,
        (255, 255, 255),
        1,
        cv2.LINE_AA,
    )
    for ev in record.events:
        if ev.kind in ("red_violation", "amber_violation", "collision"):
            cv2.putText(
                img, ev.kind.replace("_", " ").upper(), (200, 60), cv2.FONT_HERSHEY_SIMPLEX, 0.9, (0, 0, 255), 2
            )
    return img


def topdown_panel(hdmap, record, vehicles, tls_states: dict, height: int) -> np.ndarray:
    """Ego-centred bird's-eye view ``(height, PANEL_W, 3)`` BGR."""
    panel = np.full((height, PANEL_W, 3), (40, 48, 40), np.uint8)
    cx, cy, yaw = record.x_m, record.y_m, record.yaw_rad
    c, s = math.cos(-yaw + math.pi / 2), math.sin(-yaw + math.pi / 2)
    origin = np.array([PANEL_W / 2, height * 0.72])

    def to_px(pts):
        pts = np.asarray(pts, float).reshape(-1, 2) - [cx, cy]
        rot = pts @ np.array([[c, s], [-s, c]])
        return (origin + np.stack([rot[:, 0], -rot[:, 1]], axis=1) / M_PER_PX).astype(np.int32)

    reach = max(PANEL_W, height) * M_PER_PX
    for lane in hdmap.lanes.values():
        if np.min(np.hypot(lane.shape[:, 0] - cx, lane.shape[:, 1] - cy)) > reach:
            continue
        w = max(1, int(round(lane.width_m / M_PER_PX * 0.9)))
        cv2.polylines(panel, [to_px(lane.shape)], False, (95, 95, 95) if not lane.internal else (80, 80, 80), w)
    for stop in hdmap.stop_lines.values():
        if math.hypot(stop.center[0] - cx, stop.center[1] - cy) > reach:
            continue
        links = hdmap.signalized_links_from(stop.lane_id)
        state = SignalState.UNKNOWN
        if links and links[0].tls_id in tls_states:
            state = SignalState.from_sumo(tls_states[links[0].tls_id][links[0].index])
        cv2.polylines(panel, [to_px([stop.left, stop.right])], False, STATE_BGR[state], 3)
    for v in vehicles:
        if math.hypot(v.x_m - cx, v.y_m - cy) > reach:
            continue
        _box(panel, to_px, v.center_xy, v.yaw_rad, v.length_m, v.width_m, (190, 190, 190))
    _box(panel, to_px, (cx - 2.3 * math.cos(yaw), cy - 2.3 * math.sin(yaw)), yaw, 4.6, 1.85, (230, 120, 30))
    cv2.putText(panel, "top-down", (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (220, 220, 220), 1, cv2.LINE_AA)
    return panel


def _box(panel, to_px, center, yaw, length, width, color) -> None:
    c, s = math.cos(yaw), math.sin(yaw)
    hl, hw = 0.5 * length, 0.5 * width
    corners = [
        (center[0] + dx * c - dy * s, center[1] + dx * s + dy * c)
        for dx, dy in ((hl, hw), (hl, -hw), (-hl, -hw), (-hl, hw))
    ]
    cv2.fillConvexPoly(panel, to_px(corners), color)


class VideoWriter:
    """MP4 writer (OpenCV's ``mp4v``), written to a temp name and renamed on close."""

    def __init__(self, path: str, fps: float, size: tuple[int, int]) -> None:
        self.path = path
        self.tmp = os.path.join(os.path.dirname(os.path.abspath(path)), f".{os.path.basename(path)}.tmp.mp4")
        self.writer = cv2.VideoWriter(self.tmp, cv2.VideoWriter_fourcc(*"mp4v"), fps, size)
        if not self.writer.isOpened():
            raise TlsimError(f"cannot open a video writer for {path}", "check the output folder is writable")
        self.frames = 0

    def write(self, bgr: np.ndarray) -> None:
        self.writer.write(bgr)
        self.frames += 1

    def close(self) -> None:
        self.writer.release()
        os.replace(self.tmp, self.path)
