import shutil
from pathlib import Path

import pytest
import yaml

from tlsim import sumo_home
from tlsim.errors import ConfigError, NetworkError, SceneError
from tlsim.hdmap import HDMap
from tlsim.scenes import available_scenes, load_scene, scenes_dir
from tlsim.scenes.build import build_scene


def test_named_scenes_exist():
    assert {"cross4", "tjunction", "corridor"} <= set(available_scenes())


@pytest.mark.parametrize("name", ["cross4", "tjunction", "corridor"])
def test_scene_loads_with_routes_and_ego(name):
    scene = load_scene(name)
    assert scene.net_file.is_file() and scene.route_files
    assert scene.spec.ego is not None
    hdmap = HDMap.from_scene(scene)
    assert scene.spec.ego.start_lane in hdmap.lanes


@pytest.mark.parametrize("name", ["cross4", "tjunction", "corridor"])
def test_rebuild_reproduces_committed_network(name, tmp_path):
    src = scenes_dir() / name
    dst = tmp_path / name
    shutil.copytree(src, dst)
    (dst / f"{name}.net.xml").unlink()
    (dst / f"{name}.net.xml").write_text("")  # build replaces it atomically
    built = build_scene(load_scene(dst))
    assert built.read_bytes() == (src / f"{name}.net.xml").read_bytes()


def test_cross4_geometry_and_program():
    """Approaches >= 250 m at 50 km/h with 3 lanes; yellow 3 s; all-red and protected-left phases."""
    import xml.etree.ElementTree as ET

    scene = load_scene("cross4")
    hdmap = HDMap.from_scene(scene)
    for arm in "NESW":
        lanes = hdmap.lanes_of_edge(f"{arm}_in")
        assert len(lanes) == 3
        for lid in lanes:
            assert hdmap.lanes[lid].length_m >= 250.0
            assert hdmap.lanes[lid].speed_mps == pytest.approx(13.89)
        dirs = {lid: {l.direction for l in hdmap.signalized_links_from(lid)} for lid in lanes}
        assert dirs[lanes[0]] == {"s", "r"} and dirs[lanes[1]] == {"s"} and dirs[lanes[2]] == {"l"}
    tll = ET.parse(scene.resolve("cross4.tll.xml")).getroot()
    phases = [(float(p.get("duration")), p.get("state")) for p in tll.iter("phase")]
    assert all(d == 3.0 for d, s in phases if "y" in s)
    assert any(set(s) == {"r"} for d, s in phases)
    # protected left: some phase where the left link of N is green while its straight is red
    assert any(s[3] == "G" and s[1] == "r" for _, s in phases)


def test_cross4_demand_has_tall_vehicles():
    text = load_scene("cross4").route_files[0].read_text()
    for vtype, height in (("truck", "3.8"), ("bus", "3.2"), ("van", "2.4"), ("car", "1.5")):
        assert f'id="{vtype}"' in text and f'height="{height}"' in text


def test_missing_scene_lists_available():
    with pytest.raises(SceneError) as err:
        load_scene("nosuchscene")
    assert "nosuchscene" in str(err.value) and "cross4" in str(err.value)


def _copy_scene(tmp_path, mutate):
    dst = tmp_path / "cross4"
    shutil.copytree(scenes_dir() / "cross4", dst)
    data = yaml.safe_load((dst / "scene.yaml").read_text())
    mutate(data)
    (dst / "scene.yaml").write_text(yaml.safe_dump(data))
    return dst


def test_unknown_key_in_scene_yaml(tmp_path):
    dst = _copy_scene(tmp_path, lambda d: d["ego"].update({"start_lan": "S_in_1"}))
    with pytest.raises(ConfigError) as err:
        load_scene(dst)
    assert "ego.start_lan" in str(err.value) and "scene.yaml" in str(err.value)


def test_bad_value_in_scene_yaml(tmp_path):
    dst = _copy_scene(tmp_path, lambda d: d["signals"]["default"][0].update({"placement": "lamp_post"}))
    with pytest.raises(ConfigError, match="signals.default\\[0\\].placement"):
        load_scene(dst)


def test_malformed_net_xml(tmp_path):
    bad = tmp_path / "broken.net.xml"
    bad.write_text("<net><edge id='a'></net>")
    with pytest.raises(NetworkError, match="malformed XML"):
        HDMap.from_scene(load_scene(bad))


def test_malformed_sumocfg(tmp_path):
    bad = tmp_path / "x.sumocfg"
    bad.write_text("<configuration><input>")
    with pytest.raises(SceneError, match="malformed XML"):
        load_scene(bad)


def test_signal_free_network(signal_free_net):
    with pytest.raises(NetworkError, match="no traffic lights"):
        HDMap.from_scene(load_scene(signal_free_net))


def test_sumocfg_resolves_relative_files():
    cfg = sumo_home.game_dir() / "cross.sumocfg"
    if not cfg.is_file():
        pytest.skip("this SUMO ships no game/cross.sumocfg")
    scene = load_scene(cfg)
    assert scene.net_file.name == "cross.net.xml"
    assert scene.route_files and all(p.is_file() for p in scene.route_files)
    assert any(p.name == "cross.tls.add.xml" for p in scene.additional_files)
