"""Two cameras of one rig on cross4: each stream gets its own ground truth of the same heads."""

import math

import numpy as np
import pytest

from tlsim.hdmap import HDMap
from tlsim.render.camera import Pose
from tlsim.render.multicam import RigRenderer
from tlsim.render.renderer import Renderer
from tlsim.render.rig import default_rig
from tlsim.scenes import load_scene
from tlsim.scenes.schema import Conditions, ExposureSpec

STATES = {"C": "GGGrrrrrGGGrrrrr"}
TARGET = "C/S_in/0#0"  # the mast-arm head over the ego's lanes, beyond the junction
DAY = Conditions(time_of_day_h=13.0, exposure=ExposureSpec(mode="random_walk", ev_mean=0.0))


@pytest.fixture(scope="module")
def hdmap():
    return HDMap.from_scene(load_scene("cross4"))


def _pose(y):
    return Pose(4.8, y, 0.0, math.pi / 2)  # northbound on S_in_1


def test_the_same_head_gets_its_box_in_each_camera(hdmap):
    rig = default_rig()
    with RigRenderer(hdmap, DAY, rig=rig, seed=3) as rr:
        frames = rr.capture(_pose(-140.0), 10.0, STATES, relevant_heads=[TARGET])
    assert set(frames) == {"wide", "tele"}
    assert [f.camera for f in frames.values()] == ["wide", "tele"]
    wide = {l.head_id: l for l in frames["wide"].lights}
    tele = {l.head_id: l for l in frames["tele"].lights}
    assert TARGET in wide and TARGET in tele
    w, t = wide[TARGET], tele[TARGET]
    assert w.distance_m == pytest.approx(t.distance_m)
    assert w.state == t.state == "green" and w.relevant and t.relevant
    ratio = rig["tele"].focal_px / rig["wide"].focal_px
    assert (t.box[2] - t.box[0]) == pytest.approx(ratio * (w.box[2] - w.box[0]), rel=0.1)
    assert t.box[2] - t.box[0] >= 5.0 > w.box[2] - w.box[0]
    # each box is where that camera's model puts the head
    for name, light in (("wide", w), ("tele", t)):
        cam = rig[name].camera
        head = next(h for h in hdmap.heads if h.id == TARGET)
        uv, _, _ = cam.project(np.array([head.position]), _pose(-140.0))
        cx, cy = 0.5 * (light.box[0] + light.box[2]), 0.5 * (light.box[1] + light.box[3])
        assert (cx, cy) == pytest.approx(tuple(uv[0]), abs=1.5)
    # 50 m out the narrow view holds fewer of the heads
    with RigRenderer(hdmap, DAY, rig=rig, seed=3) as rr:
        near = rr.capture(_pose(-50.0), 10.0, STATES)
    assert {l.head_id for l in near["tele"].lights} < {l.head_id for l in near["wide"].lights}


def test_each_camera_labels_heads_down_to_the_same_pixel_width(hdmap):
    with RigRenderer(hdmap, DAY, rig=default_rig(), seed=3) as rr:
        far = rr.capture(_pose(-200.0), 10.0, STATES)
    tele = {l.head_id: l for l in far["tele"].lights}
    assert TARGET in tele and tele[TARGET].distance_m > 200.0
    assert TARGET not in {l.head_id for l in far["wide"].lights}
    assert tele[TARGET].box[2] - tele[TARGET].box[0] > 3.0


def test_the_first_camera_renders_as_it_does_alone(hdmap):
    pose, t = _pose(-90.0), 12.0
    with Renderer(hdmap, DAY, seed=5) as alone:
        ref = [alone.capture(pose, t + k / 15, STATES) for k in range(3)]
    with RigRenderer(hdmap, DAY, rig=default_rig(), seed=5) as rr:
        both = [rr.capture(pose, t + k / 15, STATES) for k in range(3)]
    for a, b in zip(ref, both):
        assert np.array_equal(a.image, b["wide"].image)
        assert a.exposure == b["wide"].exposure
    # the telephoto's sensor is its own: its exposure walk is not the wide camera's
    assert [f["tele"].exposure.ev for f in both] != [f["wide"].exposure.ev for f in both]
