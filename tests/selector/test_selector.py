import math

import numpy as np
import pytest

from tlsim.hdmap import HDMap
from tlsim.recognition import Detection
from tlsim.render.camera import Camera, Pose
from tlsim.scenes import load_scene
from tlsim.selector import ArbiterConfig, EgoLaneSelector, TemporalArbiter
from tlsim.signals import SignalState as S


@pytest.fixture(scope="module")
def cross4_map():
    return HDMap.from_scene(load_scene("cross4"))


def _det(uv, state, half=3.0):
    return Detection((uv[0] - half, uv[1] - 2 * half, uv[0] + half, uv[1] + 2 * half), state, 0.9)


def test_selects_the_ego_lane_head_not_its_neighbour(cross4_map):
    cam = Camera()
    pose = Pose(4.8, -80.0, 0.0, math.pi / 2)
    governing = cross4_map.heads_for_link("C", 10)  # the through group of S_in
    arrow = cross4_map.heads_for_link("C", 11)      # its left-arrow neighbour
    sel = EgoLaneSelector(cam, [0.3, 0.2, 0.004, 0.004])
    proj = {p.head_id: p for p in sel.project(governing + arrow, pose)}
    dets = [_det(proj[h.id].uv, S.GREEN) for h in governing] + [_det(proj[h.id].uv, S.RED) for h in arrow]
    out = sel.select(dets, governing, pose, 0.0, other_heads=governing + arrow)
    assert out.raw_state == S.GREEN and out.state == S.GREEN and out.chosen is not None
    assert len(out.projections) == len(governing)


def test_radius_grows_with_uncertainty_and_nearness(cross4_map):
    cam = Camera()
    heads = cross4_map.heads_for_link("C", 10)
    tight = EgoLaneSelector(cam, [0.1, 0.05, 0.001, 0.001])
    loose = EgoLaneSelector(cam, [1.0, 1.0, 0.02, 0.02])
    far, near = Pose(4.8, -150.0, 0.0, math.pi / 2), Pose(4.8, -40.0, 0.0, math.pi / 2)
    r_tight = tight.project(heads, far)[0].radius_px
    assert loose.project(heads, far)[0].radius_px > r_tight
    assert tight.project(heads, near)[0].radius_px > r_tight


def test_nothing_inside_the_circle_gives_no_selection(cross4_map):
    cam = Camera()
    pose = Pose(4.8, -80.0, 0.0, math.pi / 2)
    heads = cross4_map.heads_for_link("C", 10)
    sel = EgoLaneSelector(cam, [0.2, 0.1, 0.002, 0.002])
    out = sel.select([_det((10.0, 300.0), S.RED)], heads, pose, 0.0)
    assert out.raw_state is None and out.state == S.UNKNOWN


def test_arbiter_rules():
    arb = TemporalArbiter(ArbiterConfig(hold_timeout_s=1.0, yellow_after_red_s=1.5, confirm_frames=2))
    assert arb.update(S.RED, 0.9, 0.0) == S.RED            # from UNKNOWN at once
    assert arb.update(S.YELLOW, 0.9, 0.5) == S.RED         # yellow straight after red stays red
    assert arb.update(None, 0.0, 1.2) == S.RED             # gap held
    assert arb.update(None, 0.0, 2.5) == S.UNKNOWN         # held too long
    assert arb.update(S.GREEN, 0.9, 3.0) == S.GREEN
    assert arb.update(S.RED, 0.9, 3.1) == S.GREEN          # one frame of red is flicker
    assert arb.update(S.GREEN, 0.9, 3.2) == S.GREEN
    assert arb.update(S.RED, 0.9, 3.3) == S.GREEN
    assert arb.update(S.RED, 0.9, 3.4) == S.RED            # two frames confirm
    assert arb.update(S.OFF, 0.0, 3.5) == S.RED            # off holds the colour
    assert 0.0 < arb.confidence <= 1.0 and arb.age_s(3.5) == pytest.approx(0.1)


@pytest.fixture(scope="module")
def tjunction_map():
    return HDMap.from_scene(load_scene("tjunction"))


def _tjunction_east_approach(hdmap, distance_m):
    """The through and left-arrow heads of E_in, and a camera pose ``distance_m`` before its near pole."""
    through = [h for h in hdmap.heads if h.group_id == "C/E_in/0"]
    arrow = [h for h in hdmap.heads if h.group_id == "C/E_in/1"]
    return through, arrow, Pose(10.4 + distance_m, 4.8, 0.0, math.pi)


def _shifted(dets, du):
    return [Detection((d.box[0] + du, d.box[1], d.box[2] + du, d.box[3]), d.state, d.score) for d in dets]


@pytest.mark.parametrize("distance_m", [60.0, 150.0])
def test_side_by_side_heads_keep_their_order_under_a_shift(tjunction_map, distance_m):
    # Every tjunction pole carries the arrow head 0.5 m beside the through head (no mast arm to
    # fall back on): a few px apart at range. A
    # localization error moves both detections relative to the crosses by more than their spacing;
    # the joint assignment still gives each cross its own head's detection.
    cam = Camera()
    through, arrow, pose = _tjunction_east_approach(tjunction_map, distance_m)
    sel = EgoLaneSelector(cam, [0.5, 0.5, 0.01, 0.004])
    proj = {p.head_id: p for p in sel.project(through + arrow, pose)}
    spacing = min(abs(proj[a.id].uv[0] - proj[t.id].uv[0]) for a in arrow for t in through)
    dets = [_det(proj[h.id].uv, S.GREEN, 1.0) for h in through] + [_det(proj[h.id].uv, S.RED, 1.0) for h in arrow]
    for du in (-1.5 * spacing, 1.5 * spacing):
        sel.reset()
        shifted = _shifted(dets, du)
        assert sel.select(shifted, arrow, pose, 0.0, other_heads=through + arrow).raw_state == S.RED
        sel.reset()
        assert sel.select(shifted, through, pose, 0.0, other_heads=through + arrow).raw_state == S.GREEN


def test_one_detection_between_two_close_heads_is_not_guessed(tjunction_map):
    cam = Camera()
    through, arrow, pose = _tjunction_east_approach(tjunction_map, 150.0)
    sel = EgoLaneSelector(cam, [0.5, 0.5, 0.01, 0.004])
    proj = {p.head_id: p for p in sel.project(through + arrow, pose)}
    # Only the through head of the pole nearest the arrow is detected: at 150 m it could be either.
    t = min(through, key=lambda h: min(abs(proj[a.id].uv[0] - proj[h.id].uv[0]) for a in arrow))
    out = sel.select([_det(proj[t.id].uv, S.GREEN, 1.0)], arrow, pose, 0.0, other_heads=through + arrow)
    assert out.raw_state is None
