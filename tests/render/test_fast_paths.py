"""The renderer's fast paths give the numbers of the straightforward ones."""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from tlsim.errors import TlsimError
from tlsim.hdmap import HDMap
from tlsim.render import egl_shadow, isp
from tlsim.render.camera import Camera, CameraMount, Pose
from tlsim.render.renderer import Renderer
from tlsim.scenes import load_scene
from tlsim.scenes.schema import Conditions


def test_tone_lut_equals_the_gamma_formula_on_all_4096_inputs():
    idx = np.arange(4096)
    img = np.repeat(((idx + 0.5) / 4095.0).astype(np.float32)[None, :, None], 3, axis=2)
    expected = np.rint((idx / 4095.0) ** (1 / 2.2) * 255.0).astype(np.uint8)
    out = isp.tonemap(img)
    assert out.dtype == np.uint8 and np.array_equal(out[0, :, 1], expected)
    # the former fancy-indexing lookup, on values below, inside and above the range
    rnd = np.random.default_rng(0).uniform(-0.2, 1.3, (48, 64, 3)).astype(np.float32)
    old = isp._tone_lut(2.2)[np.clip(rnd * np.float32(4095.0), 0.0, 4095.0).astype(np.int16)]
    assert np.array_equal(isp.tonemap(rnd), old)


def test_noise_drawn_ahead_on_a_worker_thread_is_the_same():
    img = np.random.default_rng(1).uniform(0.0, 1.0, (40, 56, 3)).astype(np.float32)
    rng_a, rng_b = np.random.default_rng(3), np.random.default_rng(3)
    a = isp.sensor_noise(img, 6.0, rng_a)
    with ThreadPoolExecutor(max_workers=1) as pool:
        normal = pool.submit(isp.standard_normal, isp.noise_seed(rng_b), img.shape).result()
    b = isp.sensor_noise(img, 6.0, rng_b, normal=normal)
    assert np.array_equal(a, b)
    assert rng_a.random() == rng_b.random()  # the same draws were taken


def test_bloom_in_place_and_restricted_to_the_lamp_mask_box():
    h, w = 96, 160
    img = np.tile(np.linspace(0.05, 0.5, w, dtype=np.float32), (h, 1))[..., None].repeat(3, 2)
    vv, uu = np.mgrid[0:h, 0:w]
    lamp = (uu - 80) ** 2 + (vv - 48) ** 2 <= 36
    img[lamp] = [1.0, 0.12, 0.04]
    exposed = isp.apply_exposure(img, 0.5)  # only the lamp saturates
    masked = isp.bloom(exposed, lamp)
    assert np.array_equal(masked, isp.bloom(exposed, None))
    assert np.array_equal(isp.bloom(exposed.copy(), lamp, inplace=True), masked)
    assert isp.bloom(exposed, np.zeros_like(lamp)) is exposed


def test_project_box_without_clipping_matches_the_clipping_path():
    cam = Camera(mount=CameraMount(pitch_rad=0.01))
    pose = Pose(3.0, -40.0, 0.0, 1.4)
    eye = cam.camera_position_world(pose)
    fwd = cam.look_direction_world(pose)
    unit = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float) - 0.5
    rng = np.random.default_rng(2)
    boxes = np.stack([eye + fwd * d + rng.normal(0, 3, 3) + unit * [0.3, 0.35, 1.0] for d in (8, 30, 90, 180)])
    straddle = eye + unit * [4.0, 2.0, 2.0]
    fast = cam.project_box(boxes, pose)
    general = cam.project_box(np.concatenate([boxes, straddle[None]]), pose)
    assert np.array_equal(fast.boxes_px, general.boxes_px[:4], equal_nan=True)
    assert np.array_equal(fast.in_view, general.in_view[:4])
    assert np.array_equal(fast.fully_in_view, general.fully_in_view[:4])


def test_camera_extrinsics_follow_pose_and_mount():
    cam = Camera()
    pose = Pose(1.0, 2.0, 0.0, 0.3)
    rot, pos = cam.world_from_camera(pose)
    rot[:] = 0.0  # the caller's copy
    assert np.array_equal(cam.world_from_camera(pose)[1], pos) and cam.world_from_camera(pose)[0].any()
    fresh = Camera().world_from_camera(Pose(1.0, 2.0, 0.0, 0.5))
    assert np.array_equal(cam.world_from_camera(Pose(1.0, 2.0, 0.0, 0.5))[0], fresh[0])
    cam.mount = CameraMount(height_m=2.0)
    assert cam.camera_position_world(Pose(1.0, 2.0, 0.0, 0.5))[2] == pytest.approx(2.0)


def test_small_shadow_map_leaves_a_missing_plugin_alone(tmp_path):
    not_elf = tmp_path / "plugin.so"
    not_elf.write_bytes(b"not an ELF file")
    for path in (None, str(not_elf)):
        with egl_shadow.small_shadow_map(path) as hooked:
            assert not hooked


def test_egl_frames_far_from_the_shadow_box_do_not_depend_on_the_shadow_map(monkeypatch):
    scene = load_scene("cross4")
    hdmap = HDMap.from_scene(scene)
    cond = Conditions(time_of_day_h=13.0)
    pose = Pose(4.8, -120.0, 0.0, math.pi / 2)
    frames = []
    for size in (egl_shadow.SHADOW_MAP_PX, 4096):
        monkeypatch.setattr(egl_shadow, "SHADOW_MAP_PX", size)
        try:
            r = Renderer(hdmap, cond, scene.spec.occluders, seed=2, renderer="egl")
        except TlsimError:
            pytest.skip("no EGL renderer here")
        with r:
            frames.append(r.capture(pose, 10.0, {"C": "GGGrrrrrGGGrrrrr"}, 10.0))
            with egl_shadow.small_shadow_map(r.backend._plugin_path) as hooked:
                assert hooked  # the plugin's GL loader entry was found
    assert np.array_equal(frames[0].image, frames[1].image)
    assert [l.to_json() for l in frames[0].lights] == [l.to_json() for l in frames[1].lights]
