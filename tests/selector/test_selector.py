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
    assert out.raw_state == S.GREEN and out.chosen is not None and out.chosen.state == S.GREEN
    assert len(out.projections) == len(governing)
    # A first GREEN needs confirmation (the arbiter); the neighbour's RED never enters.
    for i in range(1, 30):
        out = sel.select(dets, governing, pose, i / 15, other_heads=governing + arrow)
    assert out.state == S.GREEN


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


DT = 1 / 15
PROGRAM = frozenset({(S.RED, S.GREEN), (S.GREEN, S.YELLOW), (S.YELLOW, S.RED)})  # cross4's


def _stream(arb, readings, t0=0.0, distance_m=5.0, score=0.9, crowd=0):
    """Feed ``readings`` at 15 Hz; returns the outputs."""
    return [
        arb.update(r, score if r is not None else 0.0, t0 + i * DT, distance_m, crowd, PROGRAM, "g")
        for i, r in enumerate(readings)
    ]


def _red_for(arb, seconds, distance_m=5.0):
    out = _stream(arb, [S.RED] * int(seconds * 15), distance_m=distance_m)
    assert out[-1] == S.RED
    return len(out) * DT


@pytest.mark.parametrize("distance_m", [3.0, 80.0])
@pytest.mark.parametrize("blip_frames", [1, 8])  # one frame, and 0.5 s
def test_a_green_blip_during_red_is_rejected_near_and_far(distance_m, blip_frames):
    arb = TemporalArbiter()
    t = _red_for(arb, 3.0, distance_m)
    out = _stream(arb, [S.GREEN] * blip_frames + [S.RED] * 5, t, distance_m)
    assert S.GREEN not in out
    # Missed frames inside the blip do not make it count as longer.
    out = _stream(arb, [S.GREEN, None, S.GREEN, S.OFF, S.GREEN, S.GREEN, None, S.GREEN], t + 1.0, distance_m)
    assert S.GREEN not in out


def test_a_yellow_after_a_long_red_is_rejected():
    arb = TemporalArbiter()
    t = _red_for(arb, 10.0)
    # Four seconds of confident YELLOW reads after red: cross4's program never goes red -> yellow.
    assert set(_stream(arb, [S.YELLOW] * 60, t)) == {S.RED}
    # Without a program the national default (no red -> yellow either) holds it too.
    arb.reset()
    arb.update(S.RED, 0.9, 0.0, 5.0)
    assert {arb.update(S.YELLOW, 0.9, (i + 1) * DT, 5.0) for i in range(30)} == {S.RED}
    # Overwhelming evidence does switch (a program the map does not know).
    assert S.YELLOW in _stream(arb, [S.YELLOW] * 150, 3.0)


@pytest.mark.parametrize(("distance_m", "within_s"), [(3.0, 0.6), (25.0, 0.6), (80.0, 1.4)])
def test_a_true_red_to_green_onset_is_accepted_within_the_documented_delay(distance_m, within_s):
    # The need: go_frames (8) x (1 + max(0, d - 30) / 40) confident frames; at p = 0.9 and 15 Hz,
    # 0.53 s near the line and 1.27 s at 80 m.
    arb = TemporalArbiter()
    t = _red_for(arb, 3.0, distance_m)
    out = _stream(arb, [S.GREEN] * 30, t, distance_m)
    first = out.index(S.GREEN)
    assert first * DT <= within_s
    assert all(s == S.GREEN for s in out[first:])


def test_less_confident_and_crowded_reads_need_longer():
    def delay(score=0.9, crowd=0, distance_m=60.0):
        arb = TemporalArbiter()
        t = _red_for(arb, 2.0, distance_m)
        return _stream(arb, [S.GREEN] * 90, t, distance_m, score=score, crowd=crowd).index(S.GREEN)

    assert delay(score=0.5) > delay() and delay(crowd=2) > delay()
    # Within near_m the neighbouring heads are resolved: crowding does not add to the need.
    assert delay(crowd=2, distance_m=10.0) == delay(distance_m=10.0)


def test_stopping_changes_are_quick_and_gaps_are_held():
    arb = TemporalArbiter(ArbiterConfig(hold_timeout_s=1.0))
    assert _stream(arb, [S.RED])[-1] == S.RED  # the first red at once
    out = _stream(arb, [S.GREEN] * 20, 1.0)
    assert out[-1] == S.GREEN
    assert _stream(arb, [S.YELLOW, S.YELLOW], 3.0)[-1] == S.YELLOW  # green -> yellow: two frames
    assert arb.update(S.OFF, 0.0, 3.5, 5.0, 0, PROGRAM, "g") == S.YELLOW  # off holds the colour
    assert arb.update(None, 0.0, 4.5, 5.0, 0, PROGRAM, "g") == S.UNKNOWN  # held too long
    assert 0.0 <= arb.confidence <= 1.0
    # GREEN -> RED is not in the program, but it is a change towards stopping: quick all the same.
    arb.reset()
    _stream(arb, [S.RED] + [S.GREEN] * 20)
    assert _stream(arb, [S.RED, S.RED], 2.0)[-1] == S.RED


def test_a_yellow_held_past_its_programmed_end_turns_red():
    # The released-stack search's trial 5: the recognizer read the yellow -> red change as OFF for
    # 0.5 s, and the YELLOW held over it was a go shown at a red.
    def run(cfg, gap_at_s):
        arb = TemporalArbiter(cfg)
        reads = [S.GREEN] * 20 + [S.YELLOW] * int(gap_at_s * 15) + [S.OFF] * 8
        return [arb.update(r, 0.9, i * DT, 20.0, 0, PROGRAM, "g", 3.0) for i, r in enumerate(reads)]

    end = run(ArbiterConfig(yellow_lead_s=None), 2.9)  # off: the YELLOW is held through the gap
    assert end[-8:] == [S.YELLOW] * 8
    assert ArbiterConfig().yellow_lead_s == 0.3
    out = run(ArbiterConfig(), 2.9)  # 2.8 s shown, a 3 s yellow: it ran out
    assert out[-9] == S.YELLOW and out[-8:] == [S.RED] * 8
    # Earlier in the yellow a gap holds it: a RED shown seconds early would ask a go for a stop.
    mid = run(ArbiterConfig(yellow_lead_s=0.3), 1.0)
    assert mid[-8:] == [S.YELLOW] * 8
    # Without a programmed yellow time, or where RED does not follow YELLOW, nothing changes.
    arb = TemporalArbiter(ArbiterConfig(yellow_lead_s=0.3))
    reads = [S.YELLOW] * 45 + [None] * 8
    other = frozenset({(S.YELLOW, S.GREEN), (S.GREEN, S.YELLOW)})
    shown = [arb.update(r, 0.9, i * DT, 20.0, 0, other, "g", 3.0) for i, r in enumerate(reads)]
    assert set(shown[2:]) == {S.YELLOW}  # (a first YELLOW needs two frames)
    arb.reset()
    shown = [arb.update(r, 0.9, i * DT, 20.0, 0, PROGRAM, "g", None) for i, r in enumerate(reads)]
    assert set(shown[2:]) == {S.YELLOW}


def test_a_green_after_a_yellow_past_its_time_is_judged_as_after_red():
    # The released-stack search's trial 8: a far YELLOW misread timed out to UNKNOWN, and the true
    # GREEN that followed stayed unconfirmed (YELLOW -> GREEN is not in the program) to the line.
    def run(yellow_s, gap_frames):
        arb = TemporalArbiter()
        reads = [S.YELLOW] * 8 + [None] * gap_frames + [S.GREEN] * 60
        return [arb.update(r, 0.9, i * DT, 90.0, 0, PROGRAM, "g", yellow_s) for i, r in enumerate(reads)]

    after = run(3.0, 45)  # the GREEN reads start 3.5 s after the YELLOW was first shown
    assert after[7] == S.YELLOW and after[8 + 44] == S.UNKNOWN
    first_green = after.index(S.GREEN)
    # RED -> GREEN at 90 m: go_frames x (1 + 60 / 40) = 20 confident frames, 23 reads at 0.9.
    assert first_green - (8 + 45) == 22
    # Without the program's yellow time the change stays illegal, and within it too.
    assert S.GREEN not in run(None, 45)
    within = run(3.0, 5)  # the GREEN reads start 0.9 s into the yellow
    assert within.index(S.GREEN) * DT >= 3.0


def test_a_new_governing_group_starts_afresh():
    arb = TemporalArbiter()
    _stream(arb, [S.RED] + [S.GREEN] * 20)
    assert arb.state == S.GREEN
    # The next junction's RED: a new group, so no GREEN -> RED history is carried over.
    assert arb.update(S.RED, 0.9, 5.0, 80.0, 0, PROGRAM, "next") == S.RED


def test_a_crowded_arrow_head_does_not_lend_its_state_to_the_straight_head(tjunction_map):
    # A straight-on ego at 60 m: the left arrow 0.5 m beside its through head reads GREEN, the
    # through head (truly red) is missed on the pole nearest the arrow. The arrow's detection
    # lies inside the through head's circle, but it never becomes the ego's state.
    cam = Camera()
    through, arrow, pose = _tjunction_east_approach(tjunction_map, 60.0)
    sel = EgoLaneSelector(cam, [0.5, 0.5, 0.01, 0.004])
    proj = {p.head_id: p for p in sel.project(through + arrow, pose)}
    far_through = [h for h in through if h.placement != "near_side_pole"] or through
    t = min(far_through, key=lambda h: min(abs(proj[a.id].uv[0] - proj[h.id].uv[0]) for a in arrow))
    a = min(arrow, key=lambda h: abs(proj[h.id].uv[0] - proj[t.id].uv[0]))
    assert math.dist(proj[a.id].uv, proj[t.id].uv) < proj[t.id].radius_px, "the arrow is not crowding: no test"
    red = [_det(proj[h.id].uv, S.RED, 1.0) for h in through if h.id != t.id]
    for i in range(60):
        dets = red + [_det(proj[a.id].uv, S.GREEN, 1.0)] if i < 15 else [_det(proj[a.id].uv, S.GREEN, 1.0)]
        out = sel.select(dets, through, pose, i * DT, other_heads=through + arrow)
        assert out.state != S.GREEN and out.raw_state != S.GREEN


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


def _housing(proj, state):
    """A detection box as tall as the projected housing, centred on the cross."""
    half = 0.5 * proj.height_px
    return Detection(
        (proj.uv[0] - 0.4 * half, proj.uv[1] - half, proj.uv[0] + 0.4 * half, proj.uv[1] + half), state, 0.95
    )


@pytest.mark.parametrize("distance_m", [12.0, 30.0])
def test_a_pose_error_beyond_the_circles_is_registered_on_the_pole(tjunction_map, distance_m):
    # Search trial 6 on the T-junction (tests/regression/found/): a 1 m lateral offset with a
    # 0.75 deg yaw, which the selector does not model, put the through head's cross on the red
    # arrow beside it and the through head's detection outside the circle; the ego stopped at a
    # green. Both heads of the pole are detected, so the pole's pattern shows the shift.
    cam = Camera()
    through, arrow, pose = _tjunction_east_approach(tjunction_map, distance_m)
    sel = EgoLaneSelector(cam, [0.2, 0.1, 0.002, 0.002])
    truth = {p.head_id: p for p in sel.project(through + arrow, pose)}
    dets = [_housing(truth[h.id], S.GREEN) for h in through if h.id in truth]
    dets += [_housing(truth[h.id], S.RED) for h in arrow if h.id in truth]
    est = Pose(pose.x_m, pose.y_m + 1.0, 0.0, pose.yaw_rad - 0.013)
    seen = {p.head_id: p for p in sel.project(through + arrow, est)}
    near = min(through, key=lambda h: truth[h.id].depth_m)
    shift = math.dist(seen[near.id].uv, truth[near.id].uv)
    assert shift > seen[near.id].radius_px, "the error stays inside the circle: this tests nothing"
    out = sel.select(dets, through, est, 0.0, other_heads=through + arrow)
    assert out.raw_state == S.GREEN
