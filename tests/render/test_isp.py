"""ISP: determinism, exposure, bloom, flicker statistics, blur, JPEG and input checks."""

from __future__ import annotations

import numpy as np
import pytest

from tlsim.errors import ConfigError
from tlsim.render import isp
from tlsim.render.camera import CameraIntrinsics

RED = np.array([1.0, 0.12, 0.04], dtype=np.float32)


def _scene(h: int = 96, w: int = 160) -> tuple[np.ndarray, np.ndarray]:
    """Grey gradient with one red lamp disc of radius 6 px at (80, 48)."""
    img = np.tile(np.linspace(0.05, 0.5, w, dtype=np.float32), (h, 1))[..., None].repeat(3, 2)
    vv, uu = np.mgrid[0:h, 0:w]
    lamp = (uu - 80) ** 2 + (vv - 48) ** 2 <= 36
    img[lamp] = RED
    return np.ascontiguousarray(img), lamp


def test_same_seed_same_frame():
    img, lamp = _scene()
    proc = isp.Isp()
    kw = dict(
        lamp_mask=lamp, ev=1.0, gain_db=12.0, exposure_s=0.01, ego_speed_mps=10.0, sun_uv=(20.0, 10.0), sun_strength=0.8
    )
    a = proc.process(img, rng=np.random.default_rng(7), **kw)
    b = proc.process(img, rng=np.random.default_rng(7), **kw)
    c = proc.process(img, rng=np.random.default_rng(8), **kw)
    assert a.dtype == np.uint8 and a.shape == img.shape
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_higher_ev_is_brighter():
    img, _ = _scene()
    proc = isp.Isp()
    means = [proc.process(img, rng=np.random.default_rng(0), ev=ev).mean() for ev in (-2, 0, 1)]
    assert means[0] < means[1] < means[2]


def test_bloom_whitens_core_and_halo_keeps_hue():
    img, lamp = _scene()
    img[~lamp] = 0.02  # a night background, so the halo is not lost in clipped sky
    exposed = isp.apply_exposure(img, ev=3.0)
    out = isp.tonemap(isp.bloom(exposed, lamp, threshold=1.0, strength=0.6, radius_px=4.0))
    plain = isp.tonemap(exposed)
    assert plain[48, 80].tolist() != [255, 255, 255]  # clipping alone keeps the core coloured
    assert out[48, 80].tolist() == [255, 255, 255]
    halo = out[48, 80 + 9].astype(int)  # 3 px outside the lamp edge
    background = plain[48, 80 + 9].astype(int)
    assert halo[0] > background[0] + 20
    assert halo[0] > halo[1] + 20 and halo[0] > halo[2] + 20
    # without a lamp there is nothing to bloom
    assert np.array_equal(isp.bloom(img, np.zeros_like(lamp)), img)


def test_led_closed_form_matches_monte_carlo():
    rng = np.random.default_rng(1)
    phase = rng.uniform(0.0, 1.0, size=200_000)
    for exposure_s, pwm_hz, duty in [
        (1e-3, 90.0, 0.5),
        (2e-3, 100.0, 0.3),
        (1 / 8000, 90.0, 0.2),
        (5e-3, 120.0, 0.5),
        (1 / 30, 90.0, 0.5),
    ]:
        mc = 1.0 - isp.led_lit_in_frame(exposure_s, phase, pwm_hz, duty).mean()
        closed = isp.led_dark_frame_probability(exposure_s, pwm_hz, duty)
        assert abs(mc - closed) < 0.02
        assert isp.led_visible_fraction(exposure_s, pwm_hz, duty) == pytest.approx(1 - closed)
        # the integrated on-fraction averages to the duty cycle
        assert isp.led_on_fraction(exposure_s, phase, pwm_hz, duty).mean() == pytest.approx(duty, abs=0.01)
    assert isp.led_dark_frame_probability(1 / 30, 90.0, 0.5) == 0.0


def test_led_on_fraction_exact_cases():
    # 100 Hz, duty 0.5: on during [0, 5) ms of each 10 ms period
    assert isp.led_on_fraction(2e-3, 0.0, 100.0, 0.5) == pytest.approx(1.0)
    assert isp.led_on_fraction(2e-3, 0.6, 100.0, 0.5) == 0.0
    assert isp.led_on_fraction(2e-3, 0.4, 100.0, 0.5) == pytest.approx(0.5)
    assert isp.led_on_fraction(20e-3, 0.3, 100.0, 0.5) == pytest.approx(0.5)
    with pytest.raises(ConfigError):
        isp.led_on_fraction(1e-3, 0.0, 100.0, 0.0)


def test_motion_blur_identity_at_rest_and_smears_when_moving():
    img, _ = _scene()
    assert np.array_equal(isp.motion_blur(img, 0.0, 1 / 30), img)
    moved = isp.motion_blur(img, 20.0, 1 / 30)
    assert moved.shape == img.shape and not np.allclose(moved, img)
    # the focus of expansion does not move
    assert np.allclose(moved[48, 80], img[48, 80], atol=1e-3)


def test_jpeg_round_trip_keeps_shape_and_dtype():
    img, _ = _scene()
    u8 = isp.tonemap(img)
    out = isp.jpeg(u8, 80)
    assert out.shape == u8.shape and out.dtype == np.uint8
    assert np.abs(out.astype(int) - u8).mean() < 3.0
    assert out[48, 80, 0] > out[48, 80, 1]  # channel order survives (red stays red)


def test_noise_grows_with_gain():
    flat = np.full((64, 64, 3), 0.2, np.float32)
    low = isp.sensor_noise(flat, 0.0, np.random.default_rng(0)).std()
    high = isp.sensor_noise(flat, 24.0, np.random.default_rng(0)).std()
    assert high > 4 * low


def test_sun_glare_brightens_around_the_sun():
    img = np.full((96, 160, 3), 0.1, np.float32)
    k = CameraIntrinsics(width_px=160, height_px=96)
    sun_uv, strength = isp.sun_in_view(np.array([0.1, -0.05, 1.0]), k)
    assert strength == 1.0
    out = isp.sun_glare(img, sun_uv, strength)
    su, sv = int(sun_uv[0]), int(sun_uv[1])
    assert out[sv, su].min() > 10.0 and out[sv, su].min() > out[5, 5].min() > 0.1
    assert isp.sun_in_view(np.array([0.0, 0.0, -1.0]), k) == (None, 0.0)
    assert np.array_equal(isp.sun_glare(img, None, 0.0), img)


def test_exposure_schedule_modes():
    rng = np.random.default_rng(3)
    const = isp.ExposureSchedule()
    s = const.start(rng)
    assert (s.ev, s.gain_db, s.exposure_s) == (0.0, 0.0, const.base_exposure_s)

    night = isp.ExposureSchedule(ev_mean=6.0).start(rng)  # 2 ms * 64 is past 1/30 s
    assert night.exposure_s == pytest.approx(1 / 30)
    assert night.ev + night.gain_db / (20 * np.log10(2)) == pytest.approx(6.0)

    ramp = isp.ExposureSchedule(mode="ramp", ev_start=3.0, ev_end=-1.0, ramp_start_s=1.0, ramp_duration_s=2.0)
    s = ramp.start(rng)
    evs = []
    for _ in range(60):
        s = ramp.step(s, 1 / 15, rng)
        evs.append(s.ev_target)
    assert evs[0] == 3.0 and evs[-1] == -1.0 and np.all(np.diff(evs) <= 0)

    walk = isp.ExposureSchedule(mode="random_walk", ev_mean=0.5, ev_std=0.4, tau_s=0.5)
    traces = []
    for seed in (11, 11):
        r = np.random.default_rng(seed)
        s = walk.start(r)
        trace = []
        for _ in range(3000):
            s = walk.step(s, 1 / 15, r)
            trace.append(s.ev_target)
        traces.append(trace)
    assert traces[0] == traces[1]
    assert np.mean(traces[0]) == pytest.approx(0.5, abs=0.1)
    assert np.std(traces[0]) == pytest.approx(0.4, abs=0.08)
    with pytest.raises(ConfigError, match="constant"):
        isp.ExposureSchedule(mode="auto")


def test_bad_inputs_raise_config_error():
    proc = isp.Isp()
    rng = np.random.default_rng(0)
    img, lamp = _scene()
    with pytest.raises(ConfigError, match=r"\(H, W, 3\)"):
        proc.process(img[..., :2], rng=rng)
    with pytest.raises(ConfigError, match="float32"):
        proc.process((img * 255).astype(np.uint8), rng=rng)
    with pytest.raises(ConfigError, match="lamp_mask"):
        proc.process(img, rng=rng, lamp_mask=lamp[:10])
    with pytest.raises(ConfigError, match="uint8"):
        isp.jpeg(img, 90)
    with pytest.raises(ConfigError, match="jpeg_quality"):
        isp.IspParams(jpeg_quality=0)
