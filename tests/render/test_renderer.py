"""Ground truth and conditions of the real pybullet renderer on cross4 (no SUMO traffic needed)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from tlsim.hdmap import HDMap
from tlsim.render.camera import Pose
from tlsim.render.isp import led_dark_frame_probability
from tlsim.render.renderer import Renderer
from tlsim.scenes import load_scene
from tlsim.scenes.schema import Conditions, ExposureSpec, FlickerSpec, Occluder, SunSpec
from tlsim.traffic.types import VehicleState

CALM = ExposureSpec(mode="constant", ev_mean=0.0)
NO_FLICKER = FlickerSpec(enabled=False)
# NS through green (links 0-2, 8-10), everything else red: the S_in straight head is green,
# its left arrow red.
STATES = {"C": "GGGrrrrrGGGrrrrr"}


@pytest.fixture(scope="module")
def cross4():
    scene = load_scene("cross4")
    return scene, HDMap.from_scene(scene)


def _render(hdmap, pose, conditions, occluders=(), states=STATES, t_s=10.0, seed=0, frames=1, dt=1 / 15):
    with Renderer(hdmap, conditions, occluders, seed=seed) as r:
        out = [r.capture(pose, t_s + k * dt, states) for k in range(frames)]
    return out


def _approach_pose(y):
    return Pose(4.8, y, 0.0, math.pi / 2)  # northbound on S_in_1


def test_lit_head_boxes_hold_their_colour(cross4):
    _, hdmap = cross4
    day = Conditions(time_of_day_h=13.0, exposure=CALM, led_flicker=NO_FLICKER)
    checked = 0
    for y in (-100.0, -70.0, -45.0):
        frame = _render(hdmap, _approach_pose(y), day)[0]
        img = frame.image.astype(int)
        for light in frame.lights:
            if light.visibility < 0.9 or light.distance_m > 100:
                continue
            u0, v0, u1, v1 = [int(round(c)) for c in light.box]
            patch = img[max(v0 - 1, 0) : v1 + 2, max(u0 - 1, 0) : u1 + 2].reshape(-1, 3)
            r, g, b = patch[:, 0], patch[:, 1], patch[:, 2]
            if light.state == "red":
                dominant = (r > 90) & (r > 1.6 * g) & (r > 1.6 * b)
            else:
                assert light.state == "green"
                dominant = (g > 90) & (g > 1.3 * r)
            assert dominant.any(), (y, light.head_id, light.state)
            checked += 1
    assert checked >= 6


def test_visibility_clear_and_behind_a_truck(cross4):
    _, hdmap = cross4
    day = Conditions(time_of_day_h=13.0, exposure=CALM, led_flicker=NO_FLICKER)
    pose = _approach_pose(-60.0)
    clear = {l.head_id: l for l in _render(hdmap, pose, day)[0].lights}
    target = "C/S_in/0#0"  # the mast-arm head over lanes 0-1, beyond the junction
    assert clear[target].visibility > 0.95 and not clear[target].occluded
    # A 3.8 m truck 15 m ahead of the camera on the ego's lane hides the far mast-arm heads.
    truck = Occluder(kind="parked_truck", lane="S_in_1", pos_m=286.4 - 60.0 + 17.0, lateral_m=0.0)
    hidden = {l.head_id: l for l in _render(hdmap, pose, day, occluders=(truck,))[0].lights}
    assert hidden[target].visibility < 0.2 and hidden[target].occluded


def test_ground_truth_fields(cross4):
    _, hdmap = cross4
    frame = _render(hdmap, _approach_pose(-80.0), Conditions(time_of_day_h=13.0, exposure=CALM))[0]
    assert frame.image.shape == (384, 640, 3) and frame.image.dtype == np.uint8
    ids = {l.head_id for l in frame.lights}
    assert {"C/S_in/0#0", "C/S_in/1#0"} <= ids
    for light in frame.lights:
        u0, v0, u1, v1 = light.box
        assert 0 <= u0 < u1 <= 640 and 0 <= v0 < v1 <= 384
        assert light.state in ("red", "yellow", "green", "off")
        assert 0.0 <= light.visibility <= 1.0
        assert 5.0 < light.distance_m < 200.0
    heads = {l.head_id: l for l in frame.lights}
    assert heads["C/S_in/0#0"].state == "green" and heads["C/S_in/1#0"].state == "red"
    assert heads["C/S_in/1#0"].arrow == "left"
    # heads of the crossing street face away or sideways: not labelled
    assert not any(i.startswith("C/E_in") or i.startswith("C/W_in") for i in ids)


def test_a_head_cut_by_the_top_edge_whose_lit_lamp_is_outside(cross4):
    # 8 m short of the near-side pole: both pole heads lose their top (red) lamp above the
    # frame. The red head then shows two dark lenses, as an off head would; the green one
    # still shows its lit lamp.
    _, hdmap = cross4
    frame = _render(hdmap, Pose(8.0, -23.0, 0.0, math.pi / 2), Conditions(time_of_day_h=13.0, exposure=CALM))[0]
    heads = {l.head_id: l for l in frame.lights}
    red, green = heads["C/S_in/1#1"], heads["C/S_in/0#1"]
    assert red.state == "red" and red.truncated and red.box[1] == 0.0
    assert red.lamps_in_view == (False, True, True) and not red.state_seen
    assert green.state == "green" and green.lamps_in_view == (False, True, True) and green.state_seen
    mast = heads["C/S_in/1#0"]
    assert mast.lamps_in_view == (True, True, True) and mast.state_seen and not mast.truncated
    assert red.to_json()["state_seen"] is False and red.to_json()["lamps_in_view"] == [False, True, True]


def test_blinking_heads_are_labelled_by_what_the_camera_sees(cross4):
    # SUMO's ``o`` flashes the yellow lamp at 1 Hz: lit for t mod 1 < 0.5 s. A lit flash is
    # labelled yellow (a 3-frame window cannot tell it from steady yellow), a dark one off.
    _, hdmap = cross4
    day = Conditions(time_of_day_h=13.0, exposure=CALM, led_flicker=NO_FLICKER)
    blink = {"C": "o" * 16}
    lit, dark = (_render(hdmap, _approach_pose(-45.0), day, states=blink, t_s=t)[0] for t in (20.2, 20.7))
    target = "C/S_in/0#0"
    lit_l = {l.head_id: l for l in lit.lights}[target]
    dark_l = {l.head_id: l for l in dark.lights}[target]
    assert (lit_l.state, lit_l.state6) == ("yellow", "YELLOW")
    assert (dark_l.state, dark_l.state6) == ("off", "OFF")
    assert all(l.state == "yellow" for l in lit.lights) and all(l.state == "off" for l in dark.lights)

    def yellow_px(frame, box):
        u0, v0, u1, v1 = [int(round(c)) for c in box]
        patch = frame.image.astype(int)[max(v0 - 1, 0) : v1 + 2, max(u0 - 1, 0) : u1 + 2].reshape(-1, 3)
        r, g, b = patch[:, 0], patch[:, 1], patch[:, 2]
        return int(np.sum((r > 120) & (g > 60) & (r > 1.5 * b) & (g > 1.5 * b)))

    # the labels follow the pixels: the lit flash shows a yellow lamp, the dark one none
    assert yellow_px(lit, lit_l.box) >= 3 and yellow_px(dark, dark_l.box) == 0


def _mean(frames):
    return float(np.mean([f.image.mean() for f in frames]))


def test_conditions_change_image_statistics(cross4):
    _, hdmap = cross4
    pose = _approach_pose(-80.0)
    base = Conditions(time_of_day_h=13.0, exposure=CALM, led_flicker=NO_FLICKER)
    day = _mean(_render(hdmap, pose, base))
    over = _mean(_render(hdmap, pose, replace(base, exposure=ExposureSpec(mode="constant", ev_mean=2.0))))
    night = _mean(_render(hdmap, pose, replace(base, time_of_day_h=23.0)))
    glare_cond = replace(base, time_of_day_h=18.0, sun=SunSpec(azimuth_deg=0.0, elevation_deg=4.0))
    no_glare = replace(base, time_of_day_h=18.0, sun=SunSpec(azimuth_deg=180.0, elevation_deg=4.0))
    glare, shade = _render(hdmap, pose, glare_cond)[0].image, _render(hdmap, pose, no_glare)[0].image
    assert over > day + 25
    assert night < 0.5 * day
    assert glare[:192].mean() > shade[:192].mean() + 10  # the sun ahead brightens the upper half
    # a random-walk exposure moves the brightness frame to frame
    walk = _render(
        hdmap, pose, replace(base, exposure=ExposureSpec(mode="random_walk", ev_std=0.8, tau_s=0.5)), frames=8
    )
    assert np.std([f.image.mean() for f in walk]) > 2.0
    # motion blur and JPEG leave shape and type alone
    frames = _render(hdmap, pose, replace(base, jpeg_quality=60))
    assert frames[0].image.shape == (384, 640, 3)


def test_led_flicker_dark_rate(cross4):
    _, hdmap = cross4
    flicker = FlickerSpec(enabled=True, pwm_hz=100.0, duty=0.35)
    cond = Conditions(time_of_day_h=13.0, exposure=ExposureSpec(mode="constant", ev_mean=-2.0), led_flicker=flicker)
    frames = _render(hdmap, _approach_pose(-70.0), cond, frames=60, dt=0.067, seed=3)
    lit = [l for f in frames for l in f.lights if l.state in ("red", "green")]
    rate = np.mean([l.flickered_dark for l in lit])
    exposure_s = frames[0].exposure.exposure_s
    expected = float(led_dark_frame_probability(exposure_s, 100.0, 0.35))
    assert expected == pytest.approx(1 - 0.35 - exposure_s * 100.0)
    assert len(lit) >= 200
    assert rate == pytest.approx(expected, abs=0.08)
    # without flicker no lamp ever images dark
    steady = _render(hdmap, _approach_pose(-70.0), replace(cond, led_flicker=NO_FLICKER), frames=5)
    assert not any(l.flickered_dark for f in steady for l in f.lights)


def test_same_seed_same_frame(cross4):
    _, hdmap = cross4
    cond = Conditions(time_of_day_h=16.0)
    a = _render(hdmap, _approach_pose(-90.0), cond, seed=5, frames=2)
    b = _render(hdmap, _approach_pose(-90.0), cond, seed=5, frames=2)
    assert all(np.array_equal(x.image, y.image) for x, y in zip(a, b))
    assert [l.to_json() for l in a[1].lights] == [l.to_json() for l in b[1].lights]


def _car(vid, x, y, yaw, kind="car"):
    length, height = (4.5, 1.5) if kind == "car" else (12.0, 3.2)
    return VehicleState(vid, kind, "passenger", x, y, 0.0, yaw, 0.0, length, 1.8, height, "", (0, 0, 0, 255))


def test_a_rebuilt_world_renders_the_frames_of_a_new_one(cross4):
    """The render worker's world, rebuilt for the next episode's seed, draws that episode's frames to the bit."""
    _, hdmap = cross4
    cond = Conditions(time_of_day_h=16.0)
    pose = _approach_pose(-60.0)
    first = [_car("a", 4.8, -30.0, math.pi / 2, "bus"), _car("b", -4.8, 20.0, -math.pi / 2)]
    second = [_car("c", 4.8, -25.0, math.pi / 2), _car("a", 12.0, 1.5, 0.0)]

    def frames(r, vehicles):
        r.sync(vehicles)
        return [r.capture(pose, 10.0 + k / 15, STATES) for k in range(2)]

    with Renderer(hdmap, cond, seed=3) as fresh:
        want = frames(fresh, second)
    with Renderer(hdmap, cond, seed=2) as owner:
        frames(owner, first)
        again = Renderer(hdmap, cond, seed=3, world=owner.backend)
        got = frames(again, second)
        again.close()  # leaves the world to its owner
        assert owner.backend.client >= 0
    assert all(np.array_equal(x.image, y.image) for x, y in zip(want, got))
    assert [l.to_json() for l in want[1].lights] == [l.to_json() for l in got[1].lights]
