"""Ground truth of the signal heads in one frame, exact by construction.

Visibility uses the depth buffer as the segmentation: a pixel of a head's unoccluded
projection (its housing silhouette, rasterised from the projected box) is visible when the
rendered depth there is not nearer than the head. ``visibility`` = visible pixels / pixels of
the unoccluded projection inside the image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Optional

import cv2
import numpy as np

from tlsim.render.camera import Camera, Pose
from tlsim.render.lamps import STATE_LAMPS, lit_lamps
from tlsim.signals import SignalState

#: tlsim state -> the NTLD 4-state training label.
STATE4 = {
    SignalState.RED: "red",
    SignalState.RED_YELLOW: "red",
    SignalState.YELLOW: "yellow",
    SignalState.GREEN: "green",
    SignalState.OFF: "off",
    SignalState.UNKNOWN: "off",
}

#: Flag thresholds.
OCCLUDED_BELOW = 0.8  # visibility below this -> occluded
SMALL_BELOW_PX = 6.0  # box width below this -> small
BLURRED_ABOVE_PX = 1.5  # motion-blur streak at the head above this -> blurred
FLICKER_DARK_BELOW = 1e-6  # a lit lamp whose PWM was off for the whole exposure -> flickered dark
MAX_RANGE_M = 200.0  # for the wide camera; see label_range_m
FACING_MIN_COS = 0.5  # heads seen more than 60 deg off their axis are not labelled


@dataclass(frozen=True)
class HeadTruth:
    """Ground truth of one head in view (the labels of the dataset)."""

    head_id: str
    box: tuple[float, float, float, float]
    state: str
    state6: str
    visibility: float
    distance_m: float
    occluded: bool
    truncated: bool
    blurred: bool
    small: bool
    flickered_dark: bool
    relevant: bool
    arrow: str
    visible_px: int = 0
    area_px: int = 0
    lamps_in_view: tuple[bool, bool, bool] = (True, True, True)
    state_seen: bool = True

    def to_json(self) -> dict:
        d = {
            k: getattr(self, k)
            for k in (
                "head_id",
                "state",
                "state6",
                "occluded",
                "truncated",
                "blurred",
                "small",
                "flickered_dark",
                "relevant",
                "arrow",
                "state_seen",
            )
        }
        d["lamps_in_view"] = [bool(v) for v in self.lamps_in_view]
        d["box"] = [round(float(v), 2) for v in self.box]
        d["visibility"] = round(float(self.visibility), 3)
        d["distance_m"] = round(float(self.distance_m), 2)
        return d


@dataclass
class HeadView:
    """Geometry of a head in this frame, computed once and shared by emission and ground truth."""

    head_id: str
    box: np.ndarray  # (4,) clipped to the image
    silhouette: np.ndarray  # (K, 2) convex hull of the projected housing [px]
    depth_m: float  # optical depth of the head centre [m]
    distance_m: float
    truncated: bool
    center_uv: np.ndarray = field(default_factory=lambda: np.zeros(2))


def label_range_m(camera: Camera) -> float:
    """How far [m] heads are labelled in ``camera``: :data:`MAX_RANGE_M` for the 40 deg camera, and
    as far as a head keeps the same width in pixels (1.5 px) in any other (518 m for the 16 deg one)."""
    return MAX_RANGE_M * camera.intrinsics.fx / Camera().intrinsics.fx


def head_views(
    camera: Camera,
    pose: Pose,
    heads,
    corners: Optional[Mapping[str, np.ndarray]] = None,
    range_m: float = MAX_RANGE_M,
) -> list[HeadView]:
    """Heads whose front faces the camera, lie within ``range_m`` [m] and project into the image.

    ``corners`` may hold each head's :meth:`~tlsim.hdmap.model.SignalHead.corners` by id (they are static).
    """
    cam_pos = camera.camera_position_world(pose)
    out = []
    for head in _maybe_in_view(cam_pos, heads, range_m):
        pos = np.array(head.position)
        to_cam = cam_pos - pos
        dist = float(np.linalg.norm(to_cam))
        if dist > range_m or dist < 1.0:
            continue
        facing = np.array([math.cos(head.yaw_rad), math.sin(head.yaw_rad), 0.0])
        if float(np.dot(facing, to_cam / dist)) < FACING_MIN_COS:
            continue  # seen from the side or back: no readable lamps
        box_corners = corners[head.id] if corners is not None else head.corners()
        uv, depth, front = camera.project(box_corners, pose)
        if not front.all():
            continue
        proj = camera.project_box(box_corners, pose)
        if not bool(proj.in_view[0]):
            continue
        hull = cv2.convexHull(uv.astype(np.float32)).reshape(-1, 2)
        c_uv, c_depth, _ = camera.project(pos[None], pose)
        out.append(
            HeadView(head.id, proj.boxes_px[0], hull, float(c_depth[0]), dist, not bool(proj.fully_in_view[0]), c_uv[0])
        )
    return out


def _maybe_in_view(cam_pos: np.ndarray, heads, range_m: float) -> list:
    """The heads not clearly out of range or facing away: a vectorised pre-filter with a margin, so that
    the exact per-head tests of :func:`head_views` alone decide every case near a threshold."""
    heads = list(heads)
    if len(heads) < 2:
        return heads
    to_cam = cam_pos - np.array([h.position for h in heads], dtype=np.float64)
    dist = np.sqrt(np.einsum("ij,ij->i", to_cam, to_cam))
    yaw = np.array([h.yaw_rad for h in heads])
    with np.errstate(divide="ignore", invalid="ignore"):
        facing = (np.cos(yaw) * to_cam[:, 0] + np.sin(yaw) * to_cam[:, 1]) / dist
    margin = 1e-6
    keep = (dist <= range_m + margin) & (dist >= 1.0 - margin) & ~(facing < FACING_MIN_COS - margin)
    return [h for h, k in zip(heads, keep) if k]


def visibility(view: HeadView, depth_m: np.ndarray, tolerance_m: float = 0.6) -> tuple[float, int, int]:
    """``(visibility, visible_px, area_px)`` of a head from the depth buffer.

    For heads smaller than a pixel, the pixel under the centre decides.
    """
    h, w = depth_m.shape
    u0, v0, u1, v1 = view.box
    x0, y0 = max(int(math.floor(u0)) - 1, 0), max(int(math.floor(v0)) - 1, 0)
    x1, y1 = min(int(math.ceil(u1)) + 1, w), min(int(math.ceil(v1)) + 1, h)
    if x1 <= x0 or y1 <= y0:
        return 0.0, 0, 0
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    pts = np.round((view.silhouette - [x0, y0]) * 16).astype(np.int32)
    cv2.fillConvexPoly(mask, pts, 1, lineType=cv2.LINE_8, shift=4)
    area = int(mask.sum())
    region = depth_m[y0:y1, x0:x1]
    if area == 0:
        cu, cv_ = int(np.clip(view.center_uv[0], 0, w - 1)), int(np.clip(view.center_uv[1], 0, h - 1))
        vis = 1.0 if depth_m[cv_, cu] >= view.depth_m - tolerance_m else 0.0
        return vis, int(vis), 1
    visible = int(((region >= view.depth_m - tolerance_m) & (mask > 0)).sum())
    return visible / area, visible, area


def lamps_in_view(camera: Camera, pose: Pose, lamp_centers_world: np.ndarray) -> tuple[bool, ...]:
    """Whether each lamp's centre (``(3, 3)`` world [m], red first) projects inside the image.

    A lamp whose centre is past the frame edge shows at most half its disc; a near head is
    cut by the top edge first, which takes its red lamp.
    """
    uv, _, front = camera.project(np.asarray(lamp_centers_world, dtype=np.float64), pose)
    w, h = camera.intrinsics.width_px, camera.intrinsics.height_px
    with np.errstate(invalid="ignore"):
        inside = front & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    return tuple(bool(v) for v in inside)


def state_seen(state: SignalState, in_view: tuple[bool, ...]) -> bool:
    """Whether the lamps in view tell the 4-state label: every state that lights the same lamps
    among those in view has the same label.

    A head cut by the frame edge with its lit lamp outside looks exactly like an off head (or
    red-yellow like yellow); its label then cannot come from the image, so the dataset reader
    makes it an ignore region, as DTLD's ``unknown``. A flickered-dark lamp is in view and
    still counts as lit: recovering it is the past frames' job.
    """
    label = STATE4[state]
    shown = tuple(on for on, seen in zip(STATE_LAMPS[state], in_view) if seen)
    for other, lit in STATE_LAMPS.items():
        if STATE4[other] != label and tuple(on for on, seen in zip(lit, in_view) if seen) == shown:
            return False
    return True


def motion_blur_px(camera: Camera, uv: np.ndarray, depth_m: float, speed_mps: float, exposure_s: float) -> float:
    """Length [px] of the zoom-blur streak at ``uv`` for forward motion (radial from the principal point)."""
    k = camera.intrinsics
    r = math.hypot(uv[0] - k.cx, uv[1] - k.cy)
    travel = speed_mps * exposure_s
    return r * travel / max(depth_m - travel, 0.5)


def visible_state(sumo_char: str, t_s: float) -> SignalState:
    """The state a camera sees for one SUMO link-state character at time ``t_s`` [s].

    SUMO's state, except for blinking (``o``): YELLOW while the yellow lamp is lit and OFF
    between flashes. A flash lasts 0.5 s, longer than a 3-frame window (0.13 s at 15 fps), so
    labelling a lit lamp OFF gave the same pixels two labels (steady and flashing yellow look
    alike). That the signal is out of service is a fact about time, not about one frame.
    """
    if sumo_char == "o":
        return SignalState.YELLOW if lit_lamps(sumo_char, t_s)[1] else SignalState.OFF
    return SignalState.from_sumo(sumo_char)


def state_labels(state: SignalState) -> tuple[str, str]:
    return STATE4[state], state.name
