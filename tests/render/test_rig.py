"""The camera rig: the shipped cameras, the options that name them, and bad camera lists."""

from __future__ import annotations

import math

import pytest

from tlsim.errors import ConfigError
from tlsim.render.camera import Camera
from tlsim.render.rig import TELE_HFOV_DEG, default_rig, parse_cameras


def test_the_wide_camera_is_todays_camera_and_the_tele_resolves_a_head_at_150_m():
    rig = default_rig()
    assert rig.names == ("wide", "tele")
    assert rig["wide"].camera.intrinsics == Camera().intrinsics
    assert rig["wide"].camera.mount == rig["tele"].camera.mount == Camera().mount
    tele = rig["tele"].camera.intrinsics
    assert (tele.width_px, tele.height_px) == (640, 384)
    assert math.degrees(tele.hfov_rad) == pytest.approx(TELE_HFOV_DEG)
    assert 0.35 * tele.fx / 150.0 >= 5.0
    assert 0.35 * rig["wide"].camera.intrinsics.fx / 150.0 < 2.5
    assert [c.name for c in rig.by_focal_length()] == ["tele", "wide"]
    assert rig.widest.name == "wide"


@pytest.mark.parametrize(
    "value, names",
    [
        (None, ("wide",)),
        ("wide", ("wide",)),
        ("rig", ("wide", "tele")),
        ("wide,tele", ("wide", "tele")),
        (["tele"], ("tele",)),
    ],
)
def test_option_values(value, names):
    assert parse_cameras(value).names == names


def test_a_camera_of_ones_own():
    rig = parse_cameras(
        [
            "wide",
            {
                "name": "tele30",
                "width_px": 960,
                "height_px": 576,
                "hfov_deg": 30,
                "mount": {"height_m": 1.6, "pitch_deg": 2},
            },
        ]
    )
    cam = rig["tele30"].camera
    assert (cam.intrinsics.width_px, cam.intrinsics.height_px) == (960, 576)
    assert math.degrees(cam.intrinsics.hfov_rad) == pytest.approx(30.0)
    assert cam.mount.height_m == 1.6 and cam.mount.pitch_rad == pytest.approx(math.radians(2.0))
    assert cam.mount.forward_m == Camera().mount.forward_m


@pytest.mark.parametrize(
    "value, match",
    [
        ("wide,fisheye", "unknown camera 'fisheye'"),
        ("wide,wide", "camera names repeat"),
        ([], "rig is empty"),
        ([{"name": "x", "hfov_deg": 200}], "outside"),
        ([{"name": "x", "zoom": 2}], "unknown keys"),
        ([{"name": "x", "mount": {"height": 1}}], "malformed mount"),
        ([{"name": "x", "width_px": "wide"}], "malformed"),
        ([{"name": "x", "mount": {"height_m": "nan"}}], "malformed"),
        (42, "expected a camera list"),
    ],
)
def test_bad_camera_lists_are_named(value, match):
    with pytest.raises(ConfigError, match=match):
        parse_cameras(value)


def test_a_scene_names_its_rig_and_an_episode_may_replace_it(tmp_path):
    import shutil

    from tlsim.loop import EpisodeSpec
    from tlsim.scenes import load_scene

    folder = tmp_path / "cross4"
    shutil.copytree("scenes/cross4", folder)
    yaml_path = folder / "scene.yaml"
    yaml_path.write_text(yaml_path.read_text() + "cameras: rig\n")
    scene = load_scene(folder)
    assert scene.spec.cameras == "rig"
    assert EpisodeSpec().rig(scene.spec.cameras).names == ("wide", "tele")
    assert EpisodeSpec(cameras="wide").rig(scene.spec.cameras).names == ("wide",)
    assert EpisodeSpec().rig(None).names == ("wide",)
    yaml_path.write_text(yaml_path.read_text().replace("cameras: rig", "cameras: wide,zoom"))
    with pytest.raises(ConfigError, match="cameras: unknown camera 'zoom'"):
        load_scene(folder)
    with pytest.raises(ConfigError, match="pipeline 'on' with a camera rig"):
        EpisodeSpec(cameras="rig", pipeline="on")
    with pytest.raises(ConfigError, match="camera mode 'all' is unknown"):
        EpisodeSpec(camera_mode="all")
