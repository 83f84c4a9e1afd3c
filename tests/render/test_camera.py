"""Camera model: projection geometry and agreement with the OpenGL matrices pybullet uses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tlsim.errors import ConfigError
from tlsim.render.camera import Camera, CameraIntrinsics, CameraMount, Pose

TILTED = CameraMount(pitch_rad=0.05, yaw_rad=0.03, roll_rad=0.02, lateral_m=0.3)
POSE = Pose(3.0, -2.0, 0.1, yaw_rad=0.7, pitch_rad=0.01, roll_rad=-0.015)


def _points_in_view(cam: Camera, pose: Pose, n: int = 50) -> np.ndarray:
    rng = np.random.default_rng(0)
    k = cam.intrinsics
    uv = rng.uniform([0, 0], [k.width_px, k.height_px], size=(n, 2))
    return cam.unproject(uv, rng.uniform(2.0, 200.0, size=n), pose)


def test_default_intrinsics_resolve_a_signal_head_at_100m():
    k = CameraIntrinsics()
    assert k.fx == pytest.approx(879.2, abs=0.1)
    assert k.fx == k.fy
    cam = Camera(k, CameraMount(pitch_rad=0.0))
    pose = Pose(0.0, 0.0)
    eye = cam.camera_position_world(pose)
    edges = eye + np.array([[100.0, 0.175, 0.0], [100.0, -0.175, 0.0]])
    uv, _, _ = cam.project(edges, pose)
    assert abs(uv[0, 0] - uv[1, 0]) >= 3.0


def test_from_fov_is_consistent():
    k = CameraIntrinsics()
    again = CameraIntrinsics.from_fov(640, 384, vfov_deg=math.degrees(k.vfov_rad))
    assert again.fx == pytest.approx(k.fx)
    assert CameraIntrinsics.from_fov(hfov_deg=40.0) == k
    with pytest.raises(ConfigError):
        CameraIntrinsics.from_fov(hfov_deg=40.0, vfov_deg=20.0)
    assert np.allclose(k.K, [[k.fx, 0, 320.0], [0, k.fy, 192.0], [0, 0, 1]])


def test_point_straight_ahead_projects_to_principal_point():
    cam = Camera(mount=CameraMount(pitch_rad=0.0))
    for yaw in (0.0, 1.0, -2.5):
        pose = Pose(10.0, 5.0, 0.3, yaw_rad=yaw)
        ahead = cam.camera_position_world(pose) + 50.0 * np.array([math.cos(yaw), math.sin(yaw), 0])
        uv, depth, in_front = cam.project(ahead[None], pose)
        assert np.allclose(uv[0], [cam.intrinsics.cx, cam.intrinsics.cy], atol=1e-9)
        assert depth[0] == pytest.approx(50.0)
        assert in_front[0]
        assert np.allclose(cam.look_direction_world(pose), [math.cos(yaw), math.sin(yaw), 0])


def test_camera_sits_on_the_mount():
    cam = Camera(mount=CameraMount(height_m=1.4, forward_m=1.5, lateral_m=0.0))
    pos = cam.camera_position_world(Pose(2.0, 3.0, 0.5, yaw_rad=math.pi / 2))
    assert np.allclose(pos, [2.0, 4.5, 1.9])


def test_left_right_up_down_land_on_the_right_side():
    cam = Camera(mount=CameraMount(pitch_rad=0.0))
    pose = Pose(0.0, 0.0, yaw_rad=math.pi / 2)  # facing north: +x (east) is to the right
    eye = cam.camera_position_world(pose)
    pts = eye + np.array([[-2.0, 30.0, 0.0], [2.0, 30.0, 0.0], [0.0, 30.0, 3.0], [0.0, 30.0, -1.0]])
    uv, _, _ = cam.project(pts, pose)
    k = cam.intrinsics
    assert uv[0, 0] < k.cx < uv[1, 0]  # west is left, east is right
    assert uv[2, 1] < k.cy < uv[3, 1]  # up is small v


def test_up_pitch_moves_horizon_down():
    pose = Pose(0.0, 0.0)
    level = Camera(mount=CameraMount(pitch_rad=0.0))
    up = Camera(mount=CameraMount(pitch_rad=0.05))
    far = level.camera_position_world(pose) + np.array([[1000.0, 0.0, 0.0]])
    assert up.project(far, pose)[0][0, 1] > level.project(far, pose)[0][0, 1]


def test_project_unproject_round_trip():
    cam = Camera(mount=TILTED)
    pts = _points_in_view(cam, POSE)
    uv, depth, in_front = cam.project(pts, POSE)
    assert in_front.all()
    assert np.allclose(cam.unproject(uv, depth, POSE), pts, atol=1e-9)
    assert np.allclose(cam.camera_to_world(cam.world_to_camera(pts, POSE), POSE), pts)


def test_points_behind_are_flagged():
    cam = Camera()
    pose = Pose(0.0, 0.0, yaw_rad=0.3)
    eye = cam.camera_position_world(pose)
    look = cam.look_direction_world(pose)
    pts = np.stack([eye + 10 * look, eye - 10 * look, eye - 0.01 * look])
    uv, depth, in_front = cam.project(pts, pose)
    assert in_front.tolist() == [True, False, False]
    assert depth[1] < 0
    assert np.isnan(uv[1:]).all()


def test_opengl_matrices_reproduce_project():
    cam = Camera(mount=TILTED)
    k = cam.intrinsics
    pts = _points_in_view(cam, POSE)
    view = np.array(cam.view_matrix(POSE)).reshape(4, 4, order="F")
    proj = np.array(cam.projection_matrix(0.1, 500.0)).reshape(4, 4, order="F")
    clip = (proj @ view @ np.c_[pts, np.ones(len(pts))].T).T
    ndc = clip[:, :3] / clip[:, 3:]
    uv_gl = np.stack([(ndc[:, 0] + 1) / 2 * k.width_px, (1 - ndc[:, 1]) / 2 * k.height_px], axis=1)
    uv, depth, _ = cam.project(pts, POSE)
    assert np.abs(uv_gl - uv).max() < 0.01
    assert np.all(np.abs(ndc[:, 2]) <= 1.0)  # inside the clip volume
    assert np.allclose(-(view @ np.c_[pts, np.ones(len(pts))].T)[2], depth)  # eye looks down -z


def test_project_box_full_partial_and_behind():
    cam = Camera(mount=CameraMount(pitch_rad=0.0))
    pose = Pose(0.0, 0.0)
    eye = cam.camera_position_world(pose)
    unit = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) - 0.5
    head = eye + [50.0, 0.0, 2.0] + unit * [0.3, 0.35, 1.0]
    edge = eye + [20.0, 7.3, 0.0] + unit * [1.0, 1.0, 1.0]  # straddles the left image border
    behind = eye + [-10.0, 0.0, 0.0] + unit
    straddle = eye + unit * [4.0, 2.0, 2.0]  # the camera is inside this box
    res = cam.project_box(np.stack([head, edge, behind, straddle]), pose)
    assert res.in_view.tolist() == [True, True, False, True]
    assert res.fully_in_view.tolist() == [True, False, False, False]
    u0, v0, u1, v1 = res.boxes_px[0]
    assert u1 - u0 >= 3.0 and v1 > v0
    assert res.boxes_px[1, 0] == 0.0
    assert np.isnan(res.boxes_px[2]).all()
    assert np.allclose(res.boxes_px[3], [0, 0, 640, 384])
    single = cam.project_box(head, pose)
    assert np.allclose(single.boxes_px, res.boxes_px[:1])


def test_bad_shapes_raise_config_error():
    cam = Camera()
    with pytest.raises(ConfigError, match=r"\(N, 3\)"):
        cam.project(np.zeros(3), Pose(0.0, 0.0))
    with pytest.raises(ConfigError, match=r"\(8, 3\)"):
        cam.project_box(np.zeros((4, 3)), Pose(0.0, 0.0))
    with pytest.raises(ConfigError):
        CameraIntrinsics(hfov_rad=4.0)
    with pytest.raises(ConfigError):
        cam.projection_matrix(1.0, 0.5)
