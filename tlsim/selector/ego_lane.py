"""Select the ego lane's signal among the detections (paper, Fig. 2).

1. From the HD map, the heads that govern the ego's next stop line on its route.
2. Each head is projected into the current frame with the *estimated* pose and the shared
   camera model (the orange cross of Fig. 2).
3. A threshold radius (the orange circle) from the localization uncertainty and the distance:

   With the head at camera coordinates ``(x_c, y_c, z_c)`` [m], focal length ``f`` [px] and
   localization stds ``s_long, s_lat`` [m], ``s_yaw, s_pitch`` [rad], plus the map's head-height
   uncertainty ``s_h`` [m], first-order error propagation gives the pixel stds::

       s_u^2 = (f s_lat / z_c)^2 + (f s_yaw)^2 + (f x_c s_long / z_c^2)^2
       s_v^2 = (f s_pitch)^2 + (f s_h / z_c)^2 + (f y_c s_long / z_c^2)^2

   and ``r = clip(k sqrt(s_u^2 + s_v^2) + h_px / 2 + r_min, r_min, r_max)`` where ``h_px`` is the
   head's projected height (a box centre may sit anywhere on it) and ``k`` = 3 (three sigma).
4. The detection whose box centre lies inside a circle and is closest to its cross (distance
   relative to the radius) is selected; its state is the frame's raw ego-lane state. One
   refinement over the paper: the other heads in view (``other_heads``, e.g. the left-arrow head
   0.5 m beside the through head on the same pole) are projected too, and detections are assigned
   to all crosses jointly (least squares, one per head, inside the circles), so a detection that
   belongs to a neighbouring head is not taken. Localization error moves the crosses of one pole
   together, so the assignment keeps the heads' left-right order even when the error exceeds
   their spacing (at 150 m the arrow head is 3 px from the through head). Only when a cross has
   other crosses within half its radius and fewer detections than heads there is the pairing a
   guess; that head is not used in that frame (see :meth:`EgoLaneSelector._match`). Heads
   seen from the side or the back (a cross street's heads on the same corner pole) take no part:
   they show no lamps, so no detection can belong to them, and counting them would make the
   ego's head look crowded and drop it (on the T-junction's east approach the south heads project
   onto the ego's near-side head from 60 m down to the line).
5. :class:`~tlsim.selector.arbiter.TemporalArbiter` stabilises it over time (it is told the
   nearest governing head's depth: close to the line GREEN needs longer evidence).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence

import numpy as np

from tlsim.hdmap.model import SignalHead
from tlsim.recognition.base import Detection
from tlsim.render.camera import Camera, CameraIntrinsics, Pose
from tlsim.selector.arbiter import ArbiterConfig, TemporalArbiter
from tlsim.selector.registration import pole_shifts
from tlsim.signals import SignalState


@dataclass(frozen=True)
class SelectorConfig:
    """Threshold-circle parameters and the arbitration rules.

    Attributes:
        k_sigma: radius in standard deviations.
        min_radius_px, max_radius_px: clip of the radius [px].
        head_height_sigma_m: uncertainty of the mapped head height [m].
        other_facing_min_cos: a non-governing head counts only when the camera is within
            ``acos`` of this (70 deg) of the direction its lamps face. The dataset labels heads
            up to 60 deg off axis; the margin covers the pose estimate's yaw and position error.
        arbiter: temporal arbitration settings.
    """

    k_sigma: float = 3.0
    min_radius_px: float = 4.0
    max_radius_px: float = 90.0
    head_height_sigma_m: float = 0.2
    other_facing_min_cos: float = 0.34
    arbiter: ArbiterConfig = field(default_factory=ArbiterConfig)


@dataclass(frozen=True)
class Projection:
    """A head projected with the estimated pose: cross ``uv`` [px], circle ``radius_px``, depth
    [m], ``pole``, the foot of the pole or mast arm that carries it (heads on one pole move
    together under a pose error: :mod:`tlsim.selector.registration`), and the housing's
    projected height ``height_px``."""

    head_id: str
    uv: tuple[float, float]
    radius_px: float
    depth_m: float
    pole: Optional[tuple[float, float]] = None
    height_px: float = 0.0


@dataclass(frozen=True)
class SelectorOutput:
    """The ego-lane state of one frame.

    Attributes:
        state: arbitrated state (UNKNOWN when nothing trustworthy is known).
        confidence: in [0, 1].
        age_s: seconds since a frame last confirmed ``state``.
        raw_state: this frame's selection before arbitration (None = nothing selected).
        chosen: the selected detection, if any.
        projections: the crosses and circles of the governing heads.
    """

    state: SignalState
    confidence: float
    age_s: float
    raw_state: Optional[SignalState]
    chosen: Optional[Detection]
    projections: tuple[Projection, ...]


#: Focal length [px] of the reference (40 deg, 640 px) camera: the arbiter's distances are its.
REFERENCE_FOCAL_PX = CameraIntrinsics().fx


@dataclass(frozen=True)
class Reading:
    """One frame's reading of the governing heads, before arbitration.

    Attributes:
        chosen: the detection taken (``None``: none).
        crowd: other heads' crosses near the taken head's (see :meth:`EgoLaneSelector._match`).
        projections: the governing heads' crosses and circles.
        distance_m: depth of the nearest governing head in front [m], scaled to the reference camera
            (the depth at which a 40 deg camera sees the head as large; ``None``: none in front).
        border_px: the taken box's distance from the image edge [px] (``None`` without one).
    """

    chosen: Optional[Detection]
    crowd: int
    projections: tuple[Projection, ...]
    distance_m: Optional[float]
    border_px: Optional[float]


def border_px(det: Optional[Detection], camera: Camera) -> Optional[float]:
    """Smallest distance [px] from ``det``'s box to the edge of ``camera``'s image (``None`` without one)."""
    if det is None:
        return None
    k = camera.intrinsics
    u0, v0, u1, v1 = det.box
    return float(min(u0, v0, k.width_px - u1, k.height_px - v1))


class EgoLaneSelector:
    """Projects the governing heads, picks the nearest detection inside the threshold circle, arbitrates.

    Args:
        camera: the shared camera model.
        localization_sigma: stds (long [m], lat [m], yaw [rad], pitch [rad]) of the pose estimate.
        config: thresholds and arbitration.
        programs: each signal group's legal state changes (``SignalGroup.transitions``) by group
            id, for the arbiter; a group missing here gets the national default.
        yellow_times: each signal group's programmed yellow time [s] (``SignalGroup.yellow_s``)
            by group id, for the arbiter's yellow rule.
    """

    def __init__(
        self,
        camera: Camera,
        localization_sigma: Sequence[float],
        config: SelectorConfig = SelectorConfig(),
        programs: Optional[Mapping[str, frozenset]] = None,
        yellow_times: Optional[Mapping[str, float]] = None,
    ) -> None:
        self.camera = camera
        self.sigma = np.asarray(localization_sigma, dtype=float)
        self.config = config
        self.programs = dict(programs or {})
        self.yellow_times = dict(yellow_times or {})
        self.arbiter = TemporalArbiter(config.arbiter)

    def reset(self) -> None:
        self.arbiter.reset()

    def project(self, heads: Sequence[SignalHead], est_pose: Pose, camera: Optional[Camera] = None) -> list[Projection]:
        """Crosses and circles of ``heads`` seen from ``est_pose`` through ``camera`` (default: the
        selector's; a rig's frame is read through the camera that took it). Heads behind it are dropped."""
        if not heads:
            return []
        camera = camera if camera is not None else self.camera
        k = camera.intrinsics
        f = k.fx
        s_long, s_lat, s_yaw, s_pitch = self.sigma
        centers = np.array([h.position for h in heads], dtype=float)
        uv, depth, front = camera.project(centers, est_pose)
        cam_pts = camera.world_to_camera(centers, est_pose)
        out = []
        for head, p_uv, z, ok, pc in zip(heads, uv, depth, front, cam_pts):
            if not ok or z < 1.0:
                continue
            x_c, y_c = pc[0], pc[1]
            su2 = (f * s_lat / z) ** 2 + (f * s_yaw) ** 2 + (f * x_c * s_long / z**2) ** 2
            sv2 = (f * s_pitch) ** 2 + (f * self.config.head_height_sigma_m / z) ** 2 + (f * y_c * s_long / z**2) ** 2
            h_px = f * head.height_m / z
            r = self.config.k_sigma * math.sqrt(su2 + sv2) + 0.5 * h_px + self.config.min_radius_px
            r = float(np.clip(r, self.config.min_radius_px, self.config.max_radius_px))
            pole = (round(head.mount[0], 1), round(head.mount[1], 1))
            out.append(Projection(head.id, (float(p_uv[0]), float(p_uv[1])), r, float(z), pole, float(h_px)))
        return out

    def select(
        self,
        detections: Sequence[Detection],
        heads: Sequence[SignalHead],
        est_pose: Pose,
        t_s: float,
        other_heads: Sequence[SignalHead] = (),
        camera: Optional[Camera] = None,
    ) -> SelectorOutput:
        """The ego-lane state at ``t_s`` from this frame's detections.

        Args:
            heads: the heads that govern the ego's next stop line.
            other_heads: other mapped heads in view; detections nearer to them are not taken.
            camera: the camera that took the frame (default: the selector's).
        """
        return self.arbitrate(self.read(detections, heads, est_pose, other_heads, camera), heads, t_s)

    def read(
        self,
        detections: Sequence[Detection],
        heads: Sequence[SignalHead],
        est_pose: Pose,
        other_heads: Sequence[SignalHead] = (),
        camera: Optional[Camera] = None,
    ) -> Reading:
        """This frame's reading of the governing heads, before arbitration (see :meth:`select`)."""
        camera = camera if camera is not None else self.camera
        projections = self.project(heads, est_pose, camera)
        governing = {h.id for h in heads}
        cam = camera.camera_position_world(est_pose)
        others = self.project(
            [h for h in other_heads if h.id not in governing and self._faces(h, cam)], est_pose, camera
        )
        chosen, crowd = self._match(detections, projections, others)
        # Depth of the nearest governing head in front; None when none is (close to the line). The
        # arbiter's need grows with it because a far head is small in the image: through a longer
        # lens it counts as the distance at which the reference camera sees it as large.
        depth = min((p.depth_m for p in projections), default=None)
        distance = None if depth is None else depth * REFERENCE_FOCAL_PX / camera.intrinsics.fx
        return Reading(chosen, crowd, tuple(projections), distance, border_px(chosen, camera))

    def arbitrate(self, reading: Reading, heads: Sequence[SignalHead], t_s: float) -> SelectorOutput:
        """The arbitrated state at ``t_s`` [s] after ``reading`` (of the governing ``heads``)."""
        chosen = reading.chosen
        raw = chosen.state if chosen is not None else None
        group = heads[0].group_id if heads else None
        state = self.arbiter.update(
            raw,
            chosen.score if chosen is not None else 0.0,
            t_s,
            reading.distance_m,
            reading.crowd,
            self.programs.get(group),
            group,
            self.yellow_times.get(group),
        )
        return SelectorOutput(state, self.arbiter.confidence, self.arbiter.age_s(t_s), raw, chosen, reading.projections)

    def _faces(self, head: SignalHead, cam_world: np.ndarray) -> bool:
        """Whether ``head``'s lamps face the camera at ``cam_world`` (3,) [m] closely enough to be read."""
        to_cam = np.asarray(cam_world[:2], float) - np.asarray(head.position[:2], float)
        dist = float(np.hypot(*to_cam))
        if dist < 1e-6:
            return False
        return (
            math.cos(head.yaw_rad) * to_cam[0] + math.sin(head.yaw_rad) * to_cam[1]
        ) / dist >= self.config.other_facing_min_cos

    @staticmethod
    def _match(
        detections: Sequence[Detection], governing: Sequence[Projection], others: Sequence[Projection]
    ) -> tuple[Optional[Detection], int]:
        """The detection taken for the governing heads (or ``None``), and its crowding.

        The crowding is the number of other heads' crosses within half the taken head's radius
        (where a detection could as well be theirs; near the line the circle is wide but the
        heads are far apart in the image).

        First each pole's crosses are registered to the detections (:func:`pole_shifts`), which
        undoes a pose error the circles do not cover when a pole shows two heads or more. Then
        detections are assigned jointly to every projected head, governing or not, one detection
        per head, minimising the sum of squared distances relative to each circle's radius, and
        only inside a circle. Localization error shifts all crosses of one pole together, so on a
        pole of side-by-side heads (the through head and its arrow, 0.5 m apart) the least-squares
        assignment keeps their left-right order: the arrow's detection goes to the arrow's cross
        even when the shift is larger than the heads' spacing. When a governing head's cross has
        other crosses within half its radius and fewer detections in its circle than such heads,
        which detection belongs to which head is a guess, and the head is not used that frame,
        unless the registration paired that detection with it (its pole's pattern decided).
        Of the governing heads left, a detection the registration paired wins over one it did not
        (a pose error too large for the circles can put an unregistered cross on the wrong head),
        then the detection nearest its mapped cross (before registration, relative to the radius).
        """
        if not detections or not governing:
            return None, 0
        from scipy.optimize import linear_sum_assignment  # lazy: scipy.optimize takes 0.7 s to import

        heads = list(governing) + list(others)
        centers = np.array([d.center for d in detections], dtype=float)
        uv = np.array([p.uv for p in heads], dtype=float)
        radius = np.array([p.radius_px for p in heads], dtype=float)
        heights = np.array([d.box[3] - d.box[1] for d in detections], dtype=float)
        sizes = np.array([p.height_px for p in heads], dtype=float)
        shifts, paired = pole_shifts(centers, heights, uv, radius, sizes, [p.pole for p in heads])
        # The ranking of the governing heads keeps the mapped crosses: a registered cross sits on
        # its detection, so its distance no longer says which head is the better read.
        mapped = np.hypot(centers[:, None, 0] - uv[None, :, 0], centers[:, None, 1] - uv[None, :, 1]) / radius[None, :]
        uv = uv + shifts
        dist = np.hypot(centers[:, None, 0] - uv[None, :, 0], centers[:, None, 1] - uv[None, :, 1])
        inside = dist <= radius[None, :]
        if not inside[:, : len(governing)].any():
            return None, 0
        rel = dist / radius[None, :]
        outside_cost = 1e6  # larger than any sum of in-circle costs: such pairs are never preferred
        rows, cols = linear_sum_assignment(np.where(inside, rel**2, outside_cost))
        chosen, best, crowding = None, (True, math.inf), 0
        for i, j in zip(rows, cols):
            if j >= len(governing) or not inside[i, j]:
                continue
            spacing = np.hypot(uv[:, 0] - uv[j, 0], uv[:, 1] - uv[j, 1])
            crowd = spacing < 0.5 * radius[j]
            if paired[j] != i and crowd.sum() > 1 and inside[:, j].sum() < crowd.sum():
                continue
            rank = (paired[j] != i, mapped[i, j])
            if rank < best:
                chosen, best = detections[i], rank
                crowding = int((spacing[len(governing) :] < 0.5 * radius[j]).sum())
        return chosen, crowding
