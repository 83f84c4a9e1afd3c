"""Which camera of the rig to read, per frame, from the HD map (Apollo's rule, with hysteresis).

Apollo's traffic-light preprocessor projects the map's lights into every camera and takes "the
camera with the longest focal length that could see all the lights": cameras are ranked by focal
length, and a camera qualifies when every projected light lies inside its image less a border
(``default_image_border_size: 100`` px on its 1920 px images). It falls back to the widest camera.

Here the lights are the heads that govern the ego's next stop line, projected with the estimated
pose through the rig's camera models (the ones the ground truth uses). A head's margin in a camera
is the smallest distance [px] from its projected housing box (all eight corners, unclipped) to
the image edge; a corner behind the camera gives no margin. A camera qualifies when every head's
margin is at least ``border_px`` (32 px: Apollo's 100 of 1920, scaled to 640 px). Hysteresis: a
camera other than the current one must clear ``border_px + hysteresis_px``, so a head that sits
at the border does not switch the stream every frame. With no governing head ahead (no map
heads, a junction without a signal) the widest camera is used.

Camera mode ``both`` reads every camera instead and keeps one reading per frame by Autoware's
fusion rule (:func:`fuse`); the NPU then runs every stream, and :func:`check_npu_budget`
refuses a model too slow for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from tlsim.errors import ConfigError
from tlsim.hdmap.model import SignalHead
from tlsim.render.camera import Camera, Pose
from tlsim.render.rig import Rig
from tlsim.selector.ego_lane import Reading


@dataclass(frozen=True)
class CameraSelectConfig:
    """The selection's margins.

    Attributes:
        border_px: the margin every governing head's box must keep inside the image [px].
        hysteresis_px: the extra margin a camera must have to be switched to [px].
    """

    border_px: float = 32.0
    hysteresis_px: float = 16.0


def head_margin_px(camera: Camera, head: SignalHead, pose: Pose) -> float:
    """Smallest distance [px] from ``head``'s projected housing box to the image edge (negative: cut
    off by it; ``-inf``: a corner is behind the camera)."""
    uv, _depth, front = camera.project(head.corners(), pose)
    if not np.all(front):
        return -math.inf
    k = camera.intrinsics
    return float(min(uv[:, 0].min(), uv[:, 1].min(), k.width_px - uv[:, 0].max(), k.height_px - uv[:, 1].max()))


class CameraSelector:
    """Per-frame camera choice over a rig (see the module docstring).

    Args:
        rig: the cameras.
        config: border and hysteresis.
    """

    def __init__(self, rig: Rig, config: CameraSelectConfig = CameraSelectConfig()) -> None:
        self.rig, self.config = rig, config
        self.current = rig.widest.name
        self.switches = 0

    def reset(self) -> None:
        self.current = self.rig.widest.name
        self.switches = 0

    def margins(self, heads: Sequence[SignalHead], est_pose: Pose) -> dict[str, float]:
        """Each camera's smallest head margin [px] (``-inf`` without heads)."""
        out = {}
        for cam in self.rig.cameras:
            out[cam.name] = min((head_margin_px(cam.camera, h, est_pose) for h in heads), default=-math.inf)
        return out

    def select(self, heads: Sequence[SignalHead], est_pose: Pose) -> str:
        """The camera to read this frame: the longest focal length that holds every head, else the widest."""
        chosen = self.rig.widest.name
        if heads and len(self.rig) > 1:
            margins = self.margins(heads, est_pose)
            for cam in self.rig.by_focal_length():
                need = self.config.border_px + (0.0 if cam.name == self.current else self.config.hysteresis_px)
                if margins[cam.name] >= need:
                    chosen = cam.name
                    break
        if chosen != self.current:
            self.current = chosen
            self.switches += 1
        return chosen


#: A box nearer than this to the image edge [px] counts as truncated in the fusion (Autoware's 5 px).
TRUNCATED_WITHIN_PX = 5.0


def fuse(readings: Mapping[str, Reading]) -> tuple[str, Reading]:
    """The camera whose reading of the governing heads stands, by Autoware's multi-camera rule.

    A reading that took a detection beats one that took none (a known state beats unknown); then
    a box more than :data:`TRUNCATED_WITHIN_PX` from the image edge beats a truncated one; then
    the higher score. Ties go to the earlier camera of the rig. ``readings`` maps camera names
    to :class:`~tlsim.selector.ego_lane.Reading` in rig order.
    """

    def rank(item):
        order, (_name, r) = item
        if r.chosen is None:
            return (0, 0, 0.0, -order)
        whole = r.border_px is not None and r.border_px > TRUNCATED_WITHIN_PX
        return (1, int(whole), float(r.chosen.score), -order)

    _, (name, reading) = max(enumerate(readings.items()), key=rank)
    return name, reading


class NpuBudgetError(ConfigError):
    """The NPU cannot keep up with the camera streams asked of it."""


def check_npu_budget(latency_s: float, streams: int, rate_hz: float, chip: str, model: str) -> float:
    """Refuse ``streams`` camera streams at ``rate_hz`` [Hz] on one NPU whose per-frame time is
    ``latency_s`` [s]; returns the frame rate the NPU reaches [frames/s].

    Two 15 Hz streams need 30 frames/s: ViTLR-3 on the RV1126 is estimated at 32.2.
    """
    need = streams * rate_hz
    fps = math.inf if latency_s <= 0 else 1.0 / latency_s
    if fps + 1e-9 < need:
        raise NpuBudgetError(
            f"{streams} camera streams at {rate_hz:g} Hz need {need:g} frames/s of the {chip} NPU, "
            f"and {model} is estimated at {fps:.1f}",
            "read one camera at a time (camera mode select), or use a lighter model or the rv1126b",
        )
    return fps
