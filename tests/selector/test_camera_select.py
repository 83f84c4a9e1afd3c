"""Camera selection over the rig: Apollo's longest-focal-length rule, its border, hysteresis, fallback."""

from __future__ import annotations

import math

import pytest

from tlsim.hdmap.model import SignalHead
from tlsim.render.camera import Pose
from tlsim.render.rig import default_rig, wide_rig
from tlsim.selector.camera_select import CameraSelectConfig, CameraSelector, head_margin_px

EGO = Pose(0.0, 0.0)


def head(x: float, y: float = 0.0, z: float = 5.5, n: int = 0) -> SignalHead:
    """A head at ``(x, y, z)`` [m] facing the ego, which looks along +x from the origin."""
    return SignalHead(f"J/w/0#{n}", "J/w/0", "J", 0, (x, y, z), math.pi, "mast_arm", (x, y), "none")


def lateral_for_margin(camera, x: float, margin_px: float) -> float:
    """The lateral offset [m] that leaves a head at ``x`` [m] ``margin_px`` from the image's right edge."""
    lo, hi = 0.0, x  # margin falls as the head moves right (negative y)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if head_margin_px(camera, head(x, -mid, 2.0), EGO) > margin_px:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def test_tele_when_every_governing_head_fits_inside_the_border():
    sel = CameraSelector(default_rig())
    assert sel.select([head(150.0), head(152.0, -4.0, 3.5, n=1)], EGO) == "tele"


def test_wide_when_a_head_leaves_the_teles_border():
    sel = CameraSelector(default_rig())
    # 30 m out, 4 m above the lens: above the telephoto's 4.8 deg half height
    assert sel.select([head(30.0)], EGO) == "wide"
    # one head near the axis, its far-side neighbour 25 m to the right at 150 m (9.5 deg off axis)
    assert sel.select([head(150.0), head(150.0, -25.0, 3.5, n=1)], EGO) == "wide"


def test_no_head_and_heads_behind_fall_back_to_wide():
    sel = CameraSelector(default_rig())
    assert sel.select([], EGO) == "wide"
    assert sel.select([head(-20.0)], EGO) == "wide"
    assert CameraSelector(wide_rig()).select([head(150.0)], EGO) == "wide"


def test_hysteresis_at_the_border():
    rig = default_rig()
    cfg = CameraSelectConfig(border_px=32.0, hysteresis_px=16.0)
    tele = rig["tele"].camera
    at = {m: head(120.0, -lateral_for_margin(tele, 120.0, m), 2.0) for m in (60.0, 40.0, 20.0)}
    for m, h in at.items():
        assert head_margin_px(tele, h, EGO) == pytest.approx(m, abs=0.01)
    sel = CameraSelector(rig, cfg)
    seen = [sel.select([at[m]], EGO) for m in (40.0, 60.0, 40.0, 20.0, 40.0, 60.0)]
    # 40 px clears the border but not border + hysteresis: it keeps whichever camera is in use
    assert seen == ["wide", "tele", "tele", "wide", "wide", "tele"]
    assert sel.switches == 3
    sel.reset()
    assert (sel.current, sel.switches) == ("wide", 0)


def test_margin_counts_the_whole_housing():
    tele = default_rig()["tele"].camera
    k = tele.intrinsics
    centre = head(150.0, 0.0, 1.4 + 0.02 * 150.0)  # on the optical axis (the mount pitches up 0.02 rad)
    box_h = k.fy * centre.height_m / 150.0
    assert head_margin_px(tele, centre, EGO) == pytest.approx(0.5 * (k.height_px - box_h), abs=1.0)


def _reading(score=None, border=50.0):
    from tlsim.recognition.base import Detection
    from tlsim.selector.ego_lane import Reading
    from tlsim.signals import SignalState

    chosen = None if score is None else Detection((10.0, 10.0, 14.0, 22.0), SignalState.RED, score)
    return Reading(chosen, 0, (), 100.0, None if chosen is None else border)


def test_fusion_follows_autowares_rule():
    from tlsim.selector.camera_select import fuse

    # a known state beats unknown, whatever the scores
    assert fuse({"wide": _reading(), "tele": _reading(0.3)})[0] == "tele"
    # a box clear of the border beats a truncated one with a higher score
    assert fuse({"wide": _reading(0.5, border=20.0), "tele": _reading(0.9, border=2.0)})[0] == "wide"
    # then the higher score; a tie goes to the rig's first camera
    assert fuse({"wide": _reading(0.5), "tele": _reading(0.9)})[0] == "tele"
    assert fuse({"wide": _reading(0.7), "tele": _reading(0.7)})[0] == "wide"
    assert fuse({"wide": _reading(), "tele": _reading()})[0] == "wide"


def test_the_npu_budget_for_both_streams():
    from tlsim.selector.camera_select import NpuBudgetError, check_npu_budget

    # ViTLR-3 on the RV1126: 32.2 frames/s carries two 15 Hz streams
    assert check_npu_budget(1 / 32.2, 2, 15.0, "rv1126", "vitlr3") == pytest.approx(32.2)
    with pytest.raises(NpuBudgetError, match=r"need 30 frames/s of the rv1126 NPU, and vitlr5 is estimated at 25\.9"):
        check_npu_budget(1 / 25.9, 2, 15.0, "rv1126", "vitlr5")
    assert check_npu_budget(1 / 25.9, 1, 15.0, "rv1126", "vitlr5") == pytest.approx(25.9)


def test_through_the_telephoto_the_arbiter_sees_the_distance_of_an_equally_large_head():
    from tlsim.render.camera import Camera
    from tlsim.selector.ego_lane import EgoLaneSelector

    rig = default_rig()
    sel = EgoLaneSelector(Camera(), (0.5, 0.2, 0.005, 0.005))
    h = head(150.0)
    wide = sel.read([], [h], EGO, camera=rig["wide"].camera)
    tele = sel.read([], [h], EGO, camera=rig["tele"].camera)
    assert wide.distance_m == pytest.approx(150.0 - 0.0, abs=1.6)  # depth from the lens, 1.5 m ahead
    assert tele.distance_m == pytest.approx(wide.distance_m * rig["wide"].focal_px / rig["tele"].focal_px)
    assert tele.distance_m < 60.0
