"""The one pinhole camera model shared by the renderer's ground truth and the HD-map selector.

Frames
------
* **World**: ENU [m], x east, y north, z up.
* **Vehicle body**: origin at the vehicle reference point on the ground, x forward, y left,
  z up. A :class:`Pose` places it in the world: ``R_world_body = Rz(yaw) @ Ry(-pitch) @ Rx(roll)``,
  so yaw is counter-clockwise from +x (east), pitch > 0 lifts the nose, roll > 0 lowers the right
  side.
* **Camera mount**: the same axis convention (x forward, y left, z up), offset from the body by
  :class:`CameraMount` and rotated by the mount's own yaw/pitch/roll with the same rule (pitch > 0
  looks up).
* **Camera optical**: OpenCV, x right, y down, z forward. ``R_mount_optical`` maps optical axes into
  the mount frame: optical x = -mount y, optical y = -mount z, optical z = mount x.

Pixels
------
``(u, v)`` are continuous image coordinates with the origin at the top-left *corner* of the top-left
pixel; pixel (column i, row j) covers ``u in [i, i+1)``, ``v in [j, j+1)``, so its centre is
``(i + 0.5, j + 0.5)`` and ``floor(u)`` is its column. The principal point of a centred camera is
therefore exactly ``(W/2, H/2)``, which is what an OpenGL symmetric frustum (pybullet) uses::

    u = fx * x_c / z_c + cx,    v = fy * y_c / z_c + cy.

``depth_m`` is always the optical-axis coordinate ``z_c`` [m], not the range along the ray.

OpenGL / pybullet
-----------------
OpenGL's eye frame looks down -z with y up, so ``eye = diag(1, -1, -1) @ optical``. The view matrix
is ``V = [[R_eye_world, t], [0, 1]]`` and the projection matrix (from K, image W x H, clip planes
n, f) is::

    P = [[2 fx / W, 0,        1 - 2 cx / W,       0          ],
         [0,        2 fy / H, 2 cy / H - 1,       0          ],
         [0,        0,        -(f + n) / (f - n), -2 f n / (f - n)],
         [0,        0,        -1,                 0          ]]

With ``clip = P @ V @ [p, 1]`` and ``ndc = clip[:3] / clip[3]``: ``u = (ndc_x + 1) / 2 * W`` and
``v = (1 - ndc_y) / 2 * H`` (pybullet returns row 0 as the top row), which equals the pinhole
formula above. pybullet takes both matrices as 16 floats in column-major order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tlsim.errors import ConfigError

#: Maps optical (OpenCV) axes into the mount frame (x forward, y left, z up); columns are the
#: optical x (right), y (down), z (forward) axes expressed in the mount frame.
_R_MOUNT_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])

#: Principal-point shift [px] for pybullet's TinyRenderer (``ER_TINY_RENDERER``). Measured with
#: pybullet 3.2.7: given the exact matrix, TinyRenderer draws a point at (u + 0.5, v - 0.5) -- it
#: puts pixel centres on integer window coordinates, and its vertical flip moves rows the other
#: way -- while EGL/OpenGL draws it at (u, v). Pass this to :meth:`Camera.projection_matrix` when
#: rendering with TinyRenderer.
TINY_RENDERER_OFFSET_PX = (-0.5, 0.5)

#: OpenCV optical -> OpenGL eye (x right, y up, looking down -z).
_GL_FROM_OPTICAL = np.diag([1.0, -1.0, -1.0])


def _rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_ypr(yaw_rad: float, pitch_rad: float, roll_rad: float) -> np.ndarray:
    """Rotation of an (x forward, y left, z up) frame; pitch > 0 raises +x (hence Ry(-pitch))."""
    return _rot_z(yaw_rad) @ _rot_y(-pitch_rad) @ _rot_x(roll_rad)


def _as_points(points: np.ndarray, name: str, width: int = 3) -> np.ndarray:
    arr = np.asarray(points, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ConfigError(
            f"{name} has shape {arr.shape}, expected (N, {width})",
            f"pass an array of shape (N, {width}); wrap a single point as [[...]]",
        )
    return arr


@dataclass(frozen=True)
class Pose:
    """Vehicle pose in the world (ENU).

    Attributes:
        x_m, y_m: reference point east / north [m].
        z_m: height of the reference point (on the ground) [m].
        yaw_rad: heading, counter-clockwise from +x (east) [rad].
        pitch_rad: nose-up pitch [rad].
        roll_rad: roll, positive lowers the right side [rad].
    """

    x_m: float
    y_m: float
    z_m: float = 0.0
    yaw_rad: float = 0.0
    pitch_rad: float = 0.0
    roll_rad: float = 0.0

    def rotation(self) -> np.ndarray:
        """``R_world_body`` (3, 3): body (x forward, y left, z up) axes in world coordinates."""
        return _rot_ypr(self.yaw_rad, self.pitch_rad, self.roll_rad)

    def position(self) -> np.ndarray:
        """Reference point in the world (3,) [m]."""
        return np.array([self.x_m, self.y_m, self.z_m], dtype=np.float64)


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics with square pixels and a centred principal point.

    The default 40 deg horizontal field of view over 640 px gives ``fx = fy ~ 879.2 px``, so a
    0.35 m wide signal head at 100 m spans about 3.1 px (the smallest head worth detecting).

    Attributes:
        width_px, height_px: image size [px].
        hfov_rad: horizontal field of view [rad], in (0, pi).
    """

    width_px: int = 640
    height_px: int = 384
    hfov_rad: float = math.radians(40.0)

    def __post_init__(self) -> None:
        if int(self.width_px) <= 0 or int(self.height_px) <= 0:
            raise ConfigError(
                f"camera size {self.width_px}x{self.height_px} px is not positive",
                "set width_px and height_px to positive integers",
            )
        if not 0.0 < self.hfov_rad < math.pi:
            raise ConfigError(
                f"camera hfov_rad={self.hfov_rad} is outside (0, pi)",
                "give the horizontal field of view in radians, e.g. 0.698 for 40 deg",
            )

    @classmethod
    def from_fov(
        cls,
        width_px: int = 640,
        height_px: int = 384,
        *,
        hfov_deg: float | None = None,
        vfov_deg: float | None = None,
    ) -> "CameraIntrinsics":
        """Build from a horizontal or a vertical field of view [deg] (exactly one of them).

        The vertical form matches pybullet's ``computeProjectionMatrixFOV(fov=vfov_deg, ...)``.
        """
        if (hfov_deg is None) == (vfov_deg is None):
            raise ConfigError(
                "CameraIntrinsics.from_fov needs exactly one of hfov_deg, vfov_deg",
                "pass hfov_deg=40.0 or vfov_deg=...",
            )
        if hfov_deg is not None:
            return cls(width_px, height_px, math.radians(hfov_deg))
        focal_px = 0.5 * height_px / math.tan(0.5 * math.radians(vfov_deg))
        return cls(width_px, height_px, 2.0 * math.atan(0.5 * width_px / focal_px))

    @property
    def fx(self) -> float:
        """Horizontal focal length [px]."""
        return 0.5 * self.width_px / math.tan(0.5 * self.hfov_rad)

    @property
    def fy(self) -> float:
        """Vertical focal length [px] (square pixels: equals ``fx``)."""
        return self.fx

    @property
    def cx(self) -> float:
        """Principal point u [px] (image centre, corner-origin convention)."""
        return 0.5 * self.width_px

    @property
    def cy(self) -> float:
        """Principal point v [px]."""
        return 0.5 * self.height_px

    @property
    def vfov_rad(self) -> float:
        """Vertical field of view [rad]."""
        return 2.0 * math.atan(0.5 * self.height_px / self.fy)

    @property
    def K(self) -> np.ndarray:  # noqa: N802 -- K is the standard name
        """3x3 camera matrix [px]."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class CameraMount:
    """Where the camera sits on the vehicle, relative to the vehicle reference point.

    Attributes:
        height_m: lens height above the ground plane of the body frame [m].
        forward_m: offset forward of the reference point [m].
        lateral_m: offset to the left [m].
        pitch_rad: up-tilt [rad]; the small default keeps high, distant heads in view.
        yaw_rad: pan, counter-clockwise (to the left) [rad].
        roll_rad: roll about the optical axis, positive lowers the right side [rad].
    """

    height_m: float = 1.4
    forward_m: float = 1.5
    lateral_m: float = 0.0
    pitch_rad: float = 0.02
    yaw_rad: float = 0.0
    roll_rad: float = 0.0

    def offset(self) -> np.ndarray:
        """Lens position in the body frame (3,) [m]."""
        return np.array([self.forward_m, self.lateral_m, self.height_m], dtype=np.float64)

    def rotation(self) -> np.ndarray:
        """``R_body_optical`` (3, 3): optical axes in body coordinates."""
        return _rot_ypr(self.yaw_rad, self.pitch_rad, self.roll_rad) @ _R_MOUNT_OPTICAL


@dataclass(frozen=True)
class BoxProjection:
    """2-D boxes of projected 3-D boxes.

    Attributes:
        boxes_px: (N, 4) ``(u0, v0, u1, v1)`` [px], clipped to the image; NaN where not in view.
        in_view: (N,) some part of the box is inside the image and in front of the camera.
        fully_in_view: (N,) every corner is in front of the camera and inside the image.
    """

    boxes_px: np.ndarray
    in_view: np.ndarray
    fully_in_view: np.ndarray


class Camera:
    """A vehicle-mounted pinhole camera.

    Args:
        intrinsics: image size and focal length.
        mount: placement on the vehicle.
    """

    def __init__(self, intrinsics: CameraIntrinsics | None = None, mount: CameraMount | None = None) -> None:
        self.intrinsics = intrinsics if intrinsics is not None else CameraIntrinsics()
        self.mount = mount if mount is not None else CameraMount()
        # ``(pose, mount, R, position)`` of the last pose: a frame projects dozens of point sets from one
        # pose. One tuple, replaced whole, so that threads sharing the camera never see a torn entry.
        self._extrinsics: tuple | None = None

    def __repr__(self) -> str:
        return f"Camera({self.intrinsics!r}, {self.mount!r})"

    # -- extrinsics ------------------------------------------------------------------------

    def world_from_camera(self, pose: Pose) -> tuple[np.ndarray, np.ndarray]:
        """``(R_world_optical (3, 3), camera position in world (3,) [m])``."""
        cached, mount = self._extrinsics, self.mount
        if cached is None or cached[0] != pose or cached[1] != mount:
            r_wb = pose.rotation()
            cached = (pose, mount, r_wb @ mount.rotation(), pose.position() + r_wb @ mount.offset())
            self._extrinsics = cached
        return cached[2].copy(), cached[3].copy()

    def camera_position_world(self, pose: Pose) -> np.ndarray:
        """Lens centre in the world (3,) [m]."""
        return self.world_from_camera(pose)[1]

    def look_direction_world(self, pose: Pose) -> np.ndarray:
        """Unit optical axis (the direction the camera looks) in the world (3,)."""
        return self.world_from_camera(pose)[0][:, 2].copy()

    def world_to_camera(self, points_world: np.ndarray, pose: Pose) -> np.ndarray:
        """World points (N, 3) [m] -> optical-frame points (N, 3) [m] (x right, y down, z fwd)."""
        pts = _as_points(points_world, "points_world")
        r_wc, c_w = self.world_from_camera(pose)
        return (pts - c_w) @ r_wc

    def camera_to_world(self, points_cam: np.ndarray, pose: Pose) -> np.ndarray:
        """Optical-frame points (N, 3) [m] -> world points (N, 3) [m]."""
        pts = _as_points(points_cam, "points_cam")
        r_wc, c_w = self.world_from_camera(pose)
        return pts @ r_wc.T + c_w

    # -- projection ------------------------------------------------------------------------

    def project(self, points_world: np.ndarray, pose: Pose) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Project world points into the image.

        Returns:
            uv: (N, 2) pixel coordinates [px]; NaN for points not in front of the camera
                (a mirrored projection would be a plausible-looking wrong answer).
            depth_m: (N,) optical-axis depth ``z_c`` [m]; negative behind the camera.
            in_front: (N,) bool, ``depth_m > 0``. Points in front may still fall outside the image.
        """
        p_c = self.world_to_camera(points_world, pose)
        depth = p_c[:, 2]
        in_front = depth > 0.0
        uv = np.full((len(p_c), 2), np.nan)
        k = self.intrinsics
        z = depth[in_front]
        uv[in_front, 0] = k.fx * p_c[in_front, 0] / z + k.cx
        uv[in_front, 1] = k.fy * p_c[in_front, 1] / z + k.cy
        return uv, depth, in_front

    def unproject(self, uv: np.ndarray, depth_m: np.ndarray, pose: Pose) -> np.ndarray:
        """Pixels (N, 2) [px] at optical-axis depths (N,) [m] -> world points (N, 3) [m]."""
        uv = _as_points(uv, "uv", width=2)
        depth = np.broadcast_to(np.asarray(depth_m, dtype=np.float64), (len(uv),))
        k = self.intrinsics
        p_c = np.stack([(uv[:, 0] - k.cx) / k.fx * depth, (uv[:, 1] - k.cy) / k.fy * depth, depth], axis=1)
        return self.camera_to_world(p_c, pose)

    def in_image(self, uv: np.ndarray) -> np.ndarray:
        """(N,) bool: pixel coordinates inside ``[0, W) x [0, H)`` (NaN counts as outside)."""
        uv = _as_points(uv, "uv", width=2)
        k = self.intrinsics
        with np.errstate(invalid="ignore"):
            return (uv[:, 0] >= 0.0) & (uv[:, 0] < k.width_px) & (uv[:, 1] >= 0.0) & (uv[:, 1] < k.height_px)

    def project_box(self, corners_world: np.ndarray, pose: Pose, near_m: float = 0.05) -> BoxProjection:
        """Axis-aligned image boxes of 3-D boxes given by their corners.

        A box that crosses the ``z_c = near_m`` plane is clipped there first: every corner pair
        with one end in front and one behind contributes its crossing point. The pairs include all
        edges of the convex hull, so the clipped hull's extreme points are all covered (diagonals
        only add interior points, which cannot widen the box).

        Args:
            corners_world: (8, 3) or (N, 8, 3) corner points [m], any order.
            pose: vehicle pose.
            near_m: clip plane depth [m].

        Returns:
            :class:`BoxProjection` with N rows (N = 1 for an (8, 3) input).
        """
        corners = np.asarray(corners_world, dtype=np.float64)
        if corners.ndim == 2:
            corners = corners[None]
        if corners.ndim != 3 or corners.shape[1:] != (8, 3):
            raise ConfigError(
                f"corners_world has shape {np.shape(corners_world)}, expected (8, 3) or (N, 8, 3)",
                "pass the 8 corners of each box in world coordinates [m]",
            )
        n = len(corners)
        p_c = self.world_to_camera(corners.reshape(-1, 3), pose).reshape(n, 8, 3)
        k = self.intrinsics
        if (p_c[..., 2] > near_m).all():
            # nothing to clip: the corners alone give the extent (the same numbers as the general path)
            u = k.fx * p_c[..., 0] / p_c[..., 2] + k.cx
            v = k.fy * p_c[..., 1] / p_c[..., 2] + k.cy
            with np.errstate(invalid="ignore"):
                raw = np.stack([np.nanmin(u, 1), np.nanmin(v, 1), np.nanmax(u, 1), np.nanmax(v, 1)], axis=1)
            return self._clip_boxes(raw, np.ones(n, bool), np.ones(n, bool))

        ia, ib = np.triu_indices(8, k=1)
        a, b = p_c[:, ia], p_c[:, ib]  # (N, 28, 3) corner pairs
        crosses = (a[..., 2] > near_m) != (b[..., 2] > near_m)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (near_m - a[..., 2]) / (b[..., 2] - a[..., 2])
        cut = a + np.where(crosses, s, 0.0)[..., None] * (b - a)
        cut[..., 2] = near_m  # exact, so rounding cannot push it behind the plane
        pts = np.concatenate([p_c, cut], axis=1)
        valid = np.concatenate([p_c[..., 2] > near_m, crosses], axis=1)

        z = np.where(valid, pts[..., 2], 1.0)
        u = np.where(valid, k.fx * pts[..., 0] / z + k.cx, np.nan)
        v = np.where(valid, k.fy * pts[..., 1] / z + k.cy, np.nan)
        any_valid = valid.any(axis=1)
        raw = np.full((n, 4), np.nan)
        if any_valid.any():
            with np.errstate(invalid="ignore"):
                raw[any_valid] = np.stack(
                    [
                        np.nanmin(u[any_valid], axis=1),
                        np.nanmin(v[any_valid], axis=1),
                        np.nanmax(u[any_valid], axis=1),
                        np.nanmax(v[any_valid], axis=1),
                    ],
                    axis=1,
                )
        return self._clip_boxes(raw, any_valid, (p_c[..., 2] > near_m).all(axis=1))

    def _clip_boxes(self, raw: np.ndarray, any_valid: np.ndarray, all_front: np.ndarray) -> BoxProjection:
        """Boxes ``raw (N, 4)`` [px] (NaN rows: nothing in front) clipped to the image, with their flags."""
        k = self.intrinsics
        with np.errstate(invalid="ignore"):
            boxes = np.stack(
                [
                    np.clip(raw[:, 0], 0.0, k.width_px),
                    np.clip(raw[:, 1], 0.0, k.height_px),
                    np.clip(raw[:, 2], 0.0, k.width_px),
                    np.clip(raw[:, 3], 0.0, k.height_px),
                ],
                axis=1,
            )
            in_view = any_valid & (boxes[:, 2] > boxes[:, 0]) & (boxes[:, 3] > boxes[:, 1])
            fully = (
                all_front
                & (raw[:, 0] >= 0.0)
                & (raw[:, 1] >= 0.0)
                & (raw[:, 2] <= k.width_px)
                & (raw[:, 3] <= k.height_px)
            )
        boxes[~in_view] = np.nan
        return BoxProjection(boxes_px=boxes, in_view=in_view, fully_in_view=fully & in_view)

    # -- OpenGL / pybullet -----------------------------------------------------------------

    def view_matrix(self, pose: Pose) -> list[float]:
        """4x4 world -> OpenGL eye transform, 16 floats column-major (pybullet ``viewMatrix``)."""
        r_wc, c_w = self.world_from_camera(pose)
        r_eye_world = _GL_FROM_OPTICAL @ r_wc.T
        view = np.eye(4)
        view[:3, :3] = r_eye_world
        view[:3, 3] = -r_eye_world @ c_w
        return view.flatten(order="F").tolist()

    def projection_matrix(
        self,
        near_m: float = 0.1,
        far_m: float = 500.0,
        offset_px: tuple[float, float] = (0.0, 0.0),
    ) -> list[float]:
        """4x4 OpenGL projection built from K, 16 floats column-major (pybullet
        ``projectionMatrix``), so pybullet renders a point on the pixel :meth:`project` gives.

        Args:
            near_m, far_m: clip plane distances [m], ``0 < near_m < far_m``.
            offset_px: ``(du, dv)`` [px] added to the principal point for the render only. OpenGL
                (pybullet's EGL / hardware renderer) needs none; pybullet's TinyRenderer samples
                pixels half a pixel off and needs :data:`TINY_RENDERER_OFFSET_PX`.
        """
        if not 0.0 < near_m < far_m:
            raise ConfigError(
                f"clip planes near_m={near_m}, far_m={far_m} are not 0 < near < far",
                "pass e.g. near_m=0.1, far_m=500.0",
            )
        k = self.intrinsics
        w, h = k.width_px, k.height_px
        proj = np.zeros((4, 4))
        proj[0, 0] = 2.0 * k.fx / w
        proj[0, 2] = 1.0 - 2.0 * (k.cx + offset_px[0]) / w
        proj[1, 1] = 2.0 * k.fy / h
        proj[1, 2] = 2.0 * (k.cy + offset_px[1]) / h - 1.0
        proj[2, 2] = -(far_m + near_m) / (far_m - near_m)
        proj[2, 3] = -2.0 * far_m * near_m / (far_m - near_m)
        proj[3, 2] = -1.0
        return proj.flatten(order="F").tolist()
