import numpy as np
import pytest

from tlsim.hdmap import HDMap, lane_position
from tlsim.hdmap.show import draw_map
from tlsim.scenes import load_scene
from tlsim.signals import SignalState
from tlsim.traffic import SessionConfig, TrafficSession


@pytest.fixture(scope="module")
def cross4_map():
    return HDMap.from_scene(load_scene("cross4"))


def test_cross4_heads_show_sumo_link_state_at_100_times(cross4_map):
    """For every signalized connection, the head the map finds shows the state SUMO reports for its link."""
    scene = load_scene("cross4")
    rng = np.random.default_rng(0)
    with TrafficSession(scene, SessionConfig(seed=0, traffic=False)) as s:
        cycle_steps = int(round(200.0 / s.step_length_s))
        sample_steps = set(rng.choice(cycle_steps, size=100, replace=False).tolist())
        seen_states = set()
        checked = 0
        for step in range(cycle_steps):
            s.step()
            if step not in sample_steps:
                continue
            sumo_state = s.tls_state_string("C")
            for link in cross4_map.links:
                heads = cross4_map.heads_for_link(link.tls_id, link.index)
                assert heads, f"no head for {link}"
                truth = s.link_state(link.tls_id, link.index)
                for head in heads:
                    assert head.state(sumo_state) == truth, (step, link, head.id)
                seen_states.add(truth)
                checked += 1
    assert checked == 100 * len(cross4_map.links)
    assert {SignalState.RED, SignalState.YELLOW, SignalState.GREEN} <= seen_states


def test_cross4_groups_and_arrows(cross4_map):
    assert len(cross4_map.links) == 16
    for arm in "NESW":
        groups = [g for g in cross4_map.groups.values() if g.approach_edge == f"{arm}_in"]
        assert len(groups) == 2
        through = next(g for g in groups if g.arrow == "none")
        left = next(g for g in groups if g.arrow == "left")
        assert through.lanes == (f"{arm}_in_0", f"{arm}_in_1") and left.lanes == (f"{arm}_in_2",)
        # the scene asks for a mast-arm head and a near-side pole head per group
        for g in groups:
            assert sorted(h.placement for h in cross4_map.heads_of_group(g.id)) == ["mast_arm", "near_side_pole"]


def test_heads_face_their_approach_and_stand_beyond_the_stop_line(cross4_map):
    stop = cross4_map.stop_lines["S_in_1"]  # northbound, stop line at y = -13.6
    heads = cross4_map.heads_for_link("C", 10)
    mast = next(h for h in heads if h.placement == "mast_arm")
    pole = next(h for h in heads if h.placement == "near_side_pole")
    assert mast.position[1] > 13.6 and mast.position[2] == pytest.approx(6.0)
    assert mast.position[0] == pytest.approx(6.4, abs=0.01)  # over the centre of lanes 0 (x=8.0) and 1 (x=4.8)
    assert pole.position[1] == pytest.approx(stop.center[1], abs=0.01) and pole.position[0] > 9.6
    assert np.cos(mast.yaw_rad - (-np.pi / 2)) == pytest.approx(1.0)  # faces south, towards the ego


def test_next_stop_query(cross4_map):
    ns = cross4_map.next_stop("S_in_1", 100.0, ["S_in", "N_out"])
    assert ns.distance_m == pytest.approx(286.4 - 100.0, abs=0.01)
    assert (ns.link.tls_id, ns.link.index) == ("C", 10) and not ns.lane_change_needed
    assert {h.id for h in ns.heads} == {h.id for h in cross4_map.heads_for_link("C", 10)}
    # from the left-turn lane, going straight needs a lane change to lane 1 or 0
    ns = cross4_map.next_stop("S_in_2", 100.0, ["S_in", "N_out"])
    assert ns.lane_change_needed and ns.lane_id in ("S_in_0", "S_in_1")
    # a left turn from the left lane uses the arrow group
    ns = cross4_map.next_stop("S_in_2", 0.0, ["S_in", "W_out"])
    assert ns.link.index == 11 and all(h.arrow == "left" for h in ns.heads)
    # past the junction there is no further signal
    assert cross4_map.next_stop("N_out_1", 10.0, ["S_in", "N_out"]) is None


def test_heads_within_radius(cross4_map):
    near = cross4_map.heads_within(0.0, 0.0, 20.0)
    assert len(near) == 16
    d = [np.hypot(*h.position[:2]) for h in near]
    assert d == sorted(d)
    assert cross4_map.heads_within(0.0, -200.0, 50.0) == []


def test_lane_position_projection(cross4_map):
    pos, lat = lane_position(cross4_map.lanes["S_in_1"], 4.8 + 0.5, -200.0)
    assert pos == pytest.approx(100.0, abs=1e-6) and lat == pytest.approx(-0.5, abs=1e-6)


def test_draw_map(cross4_map, tmp_path):
    out = draw_map(cross4_map, tmp_path / "map.png", focus_m=40.0)
    assert out.stat().st_size > 10_000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
