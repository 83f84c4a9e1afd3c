import math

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
    arrow = cross4_map.heads_for_link("C", 11)  # its left-arrow neighbour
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
    arb = TemporalArbiter(
        ArbiterConfig(hold_timeout_s=1.0, yellow_after_red_s=1.5, confirm_frames=2, green_confirm_s=1.0)
    )
    assert arb.update(S.RED, 0.9, 0.0) == S.RED  # from UNKNOWN at once
    assert arb.update(S.YELLOW, 0.9, 0.5) == S.RED  # yellow straight after red stays red
    assert arb.update(None, 0.0, 1.2) == S.RED  # gap held
    assert arb.update(None, 0.0, 2.5) == S.UNKNOWN  # held too long
    for t in (3.0, 3.2, 3.4, 3.6, 3.8):  # green needs a second of evidence
        assert arb.update(S.GREEN, 0.9, t) == S.UNKNOWN
    assert arb.update(S.GREEN, 0.9, 4.0) == S.GREEN
    assert arb.update(S.RED, 0.9, 4.1) == S.GREEN  # one frame of red is flicker
    assert arb.update(S.GREEN, 0.9, 4.2) == S.GREEN
    assert arb.update(S.RED, 0.9, 4.3) == S.GREEN
    assert arb.update(S.RED, 0.9, 4.4) == S.RED  # two frames confirm
    assert arb.update(S.OFF, 0.0, 4.5) == S.RED  # off holds the colour
    assert 0.0 < arb.confidence <= 1.0 and arb.age_s(4.5) == pytest.approx(0.1)


def test_arbiter_releases_a_stop_to_green_only_on_a_second_of_green():
    arb = TemporalArbiter(ArbiterConfig(confirm_frames=2, green_confirm_s=1.0, green_max_gap_s=0.5))
    assert arb.update(S.RED, 0.9, 0.0) == S.RED
    # Half a second of GREEN (a misread 3 m before the line) does not release the stop.
    for t in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6):
        assert arb.update(S.GREEN, 0.9, t) == S.RED
    # Another colour breaks the run: the second counts again from the next GREEN.
    assert arb.update(S.RED, 0.9, 0.7) == S.RED
    for t in (0.8, 1.0, 1.2, 1.4, 1.6):
        assert arb.update(S.GREEN, 0.9, t) == S.RED
    # Missed frames (None) and OFF inside the run do not break it ...
    assert arb.update(None, 0.0, 1.7) == S.RED
    assert arb.update(S.OFF, 0.0, 1.8) == S.RED
    assert arb.update(S.GREEN, 0.9, 1.8) == S.GREEN  # 0.8 .. 1.8 s of GREEN
    # ... but a gap longer than green_max_gap_s does.
    arb.reset()
    arb.update(S.RED, 0.9, 0.0)
    assert arb.update(S.GREEN, 0.9, 0.2) == S.RED
    assert arb.update(None, 0.0, 0.5) == S.RED
    assert arb.update(S.GREEN, 0.9, 1.3) == S.RED  # 1.1 s after the first, but unseen for 1.1 s
    for t in (1.7, 2.1):
        assert arb.update(S.GREEN, 0.9, t) == S.RED
    assert arb.update(S.GREEN, 0.9, 2.3) == S.GREEN  # 1.3 .. 2.3 s
    # Stopping colours still switch on the short rule.
    assert arb.update(S.YELLOW, 0.9, 2.4) == S.GREEN
    assert arb.update(S.YELLOW, 0.9, 2.5) == S.YELLOW
    # After a red, an UNKNOWN in between does not shorten the wait for GREEN ...
    arb.reset()
    arb.update(S.RED, 0.9, 0.0)
    assert arb.update(None, 0.0, 2.5) == S.UNKNOWN
    assert arb.update(S.GREEN, 0.9, 2.6) == S.UNKNOWN
    assert arb.update(S.GREEN, 0.9, 2.7) == S.UNKNOWN
    # ... but GREEN seen again after a gap in a GREEN (a truck hiding the head) returns at once.
    arb.reset()
    for t in (0.0, 0.4, 0.8, 1.0):
        arb.update(S.GREEN, 0.9, t)
    assert arb.state == S.GREEN
    assert arb.update(None, 0.0, 3.5) == S.UNKNOWN
    assert arb.update(S.GREEN, 0.9, 3.6) == S.GREEN
    # Far from the governing head a false GREEN is recoverable: two frames switch, as before.
    arb.reset()
    arb.update(S.RED, 0.9, 0.0, head_distance_m=60.0)
    assert arb.update(S.GREEN, 0.9, 0.1, head_distance_m=59.0) == S.RED
    assert arb.update(S.GREEN, 0.9, 0.2, head_distance_m=58.0) == S.GREEN
    arb.reset()
    arb.update(S.RED, 0.9, 0.0, head_distance_m=12.0)
    assert arb.update(S.GREEN, 0.9, 0.1, head_distance_m=11.0) == S.RED
    assert arb.update(S.GREEN, 0.9, 0.2, head_distance_m=10.0) == S.RED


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


def test_heads_seen_side_on_do_not_crowd_the_ego_head(tjunction_map):
    # 24 m before the east approach's near pole, the south approach's heads on the same corner
    # project a few px from the ego's through head, but face 90 deg away: they show no lamps and
    # are never detected. Counting them made the ego's head look crowded, and its RED was dropped.
    cam = Camera()
    through, arrow, pose = _tjunction_east_approach(tjunction_map, 24.0)
    sel = EgoLaneSelector(cam, [0.3, 0.2, 0.004, 0.004])
    proj = {p.head_id: p for p in sel.project(through + arrow, pose)}
    near = min(through, key=lambda h: proj[h.id].depth_m)
    others = tjunction_map.heads_within(pose.x_m, pose.y_m, 400.0)
    side_on = [
        p
        for p in sel.project([h for h in others if h.group_id.startswith("C/S_in")], pose)
        if math.dist(p.uv, proj[near.id].uv) < 0.5 * proj[near.id].radius_px
    ]
    assert side_on, "the scene no longer puts a side-on head beside the ego's head: this test tests nothing"
    near_arrow = min(arrow, key=lambda h: proj[h.id].depth_m)
    dets = [_det(proj[near.id].uv, S.RED, 2.0), _det(proj[near_arrow.id].uv, S.GREEN, 2.0)]
    out = sel.select(dets, through, pose, 0.0, other_heads=others)
    assert out.raw_state == S.RED and out.chosen is dets[0]
