"""The arterial scene: 70 km/h, two signals 600 m apart, 550 m approaches, trucks in the traffic.

Geometry is read from the built HD map, signal timing and traffic from a real libsumo run, and
two short closed-loop episodes (true state, ``stop_line`` agent) check the far red stop at J1
and the eastbound green wave through J1 and J2.
"""

import math
import shutil

import pytest

from tlsim.hdmap import HDMap
from tlsim.loop import EgoOverride, EpisodeSpec, build
from tlsim.scenes import load_scene, scenes_dir
from tlsim.scenes.build import build_scene
from tlsim.signals import SignalState
from tlsim.traffic import SessionConfig, TrafficSession

ARTERIAL_MPS = 70 / 3.6
#: Approaches that end at a signal, by junction.
ARTERIAL_APPROACHES = {"J1": ("W_J1", "J2_J1"), "J2": ("J1_J2", "E_J2")}
#: Link indices of the arterial movements (same layout at J1 and J2, see arterial.tll.xml).
ARTERIAL_LINKS = (3, 4, 5, 6, 10, 11, 12, 13)
CYCLE_S = 90.0
J2_OFFSET_S = 31.0


@pytest.fixture(scope="module")
def scene():
    return load_scene("arterial")


@pytest.fixture(scope="module")
def hdmap(scene):
    return HDMap.from_scene(scene)


@pytest.fixture(scope="module")
def sumo_run(scene):
    """Two cycles of SUMO past J2's offset, with traffic: state strings per step, trucks with their first time."""
    states, trucks = [], {}
    with TrafficSession(scene, SessionConfig(seed=0)) as s:
        while s.time_s < 2 * CYCLE_S + J2_OFFSET_S + 5.0:
            s.step()
            states.append((s.time_s, s.all_tls_states()))
            for v in s.vehicles():
                if v.vclass == "truck":
                    trucks.setdefault(v.id, (s.time_s, v.lane_id, v.length_m))
        step = s.step_length_s
    return states, trucks, step


def test_scene_loads_with_routes_and_ego(scene, hdmap):
    assert scene.name == "arterial"
    assert scene.net_file.is_file() and scene.route_files
    ego = scene.spec.ego
    assert ego is not None and ego.start_lane in hdmap.lanes and hdmap.lanes_of_edge(ego.end_edge)
    assert ego.depart_speed_mps == pytest.approx(19.0, abs=0.5)
    # The ego departs at least 500 m before J1's stop line.
    stop = hdmap.next_stop(ego.start_lane, ego.depart_pos_m, ["W_J1", "J1_J2", "J2_E"])
    assert stop is not None and stop.link.tls_id == "J1" and stop.distance_m >= 500.0


def test_rebuild_reproduces_committed_network(tmp_path):
    src = scenes_dir() / "arterial"
    dst = tmp_path / "arterial"
    shutil.copytree(src, dst)
    (dst / "arterial.net.xml").write_text("")  # build replaces it atomically
    built = build_scene(load_scene(dst))
    assert built.read_bytes() == (src / "arterial.net.xml").read_bytes()


def test_two_signalized_junctions_600_m_apart(hdmap):
    assert hdmap.tls_ids == ["J1", "J2"]
    j1, j2 = hdmap.junctions["J1"], hdmap.junctions["J2"]
    assert j1.type == j2.type == "traffic_light"
    assert math.dist(j1.center, j2.center) == pytest.approx(600.0, abs=0.5)
    # Both junctions have four arms, each with heads on a mast arm and a far-side pole.
    for tls, edges in ARTERIAL_APPROACHES.items():
        approaches = {g.approach_edge for g in hdmap.groups.values() if g.tls_id == tls}
        assert len(approaches) == 4 and set(edges) <= approaches
    for link in hdmap.links:
        placements = {h.placement for h in hdmap.heads_for_link(link.tls_id, link.index)}
        assert placements == {"mast_arm", "far_side_pole"}, link


def test_arterial_geometry_and_speed(hdmap):
    for edges in ARTERIAL_APPROACHES.values():
        for edge in edges:
            lanes = hdmap.lanes_of_edge(edge)
            assert len(lanes) == 2
            for lid in lanes:
                lane = hdmap.lanes[lid]
                assert lane.length_m >= 500.0, lid
                assert lane.speed_mps == pytest.approx(ARTERIAL_MPS, abs=0.01)
                assert lane.width_m == pytest.approx(3.5)
    for k in (1, 2):
        for edge in (f"N{k}_J{k}", f"S{k}_J{k}", f"J{k}_N{k}", f"J{k}_S{k}"):
            (lid,) = hdmap.lanes_of_edge(edge)
            assert 150.0 <= hdmap.lanes[lid].length_m <= 200.0
            assert hdmap.lanes[lid].speed_mps == pytest.approx(50 / 3.6, abs=0.01)


def _runs(states, tls, index):
    """``(state, start_s, end_s)`` runs of one link's state; the first and last may be cut off."""
    runs = []
    for t, all_states in states:
        st = SignalState.from_sumo(all_states[tls][index])
        if runs and runs[-1][0] == st:
            runs[-1][2] = t
        else:
            runs.append([st, t, t])
    return runs


def test_arterial_yellow_is_4_s_then_red(sumo_run):
    states, _, step = sumo_run
    for tls in ("J1", "J2"):
        for index in ARTERIAL_LINKS:
            runs = _runs(states, tls, index)
            # yellows seen whole, followed by a red seen whole
            yellows = [i for i, r in enumerate(runs) if r[0] == SignalState.YELLOW and 0 < i < len(runs) - 2]
            assert len(yellows) == 2, (tls, index)  # one per cycle
            for i in yellows:
                _, start, end = runs[i]
                assert end - start + step >= 4.0 - step, (tls, index, start)
                assert runs[i - 1][0] == SignalState.GREEN and runs[i + 1][0] == SignalState.RED
                # the red holds through the all-red and the cross street's green and yellow
                assert runs[i + 1][2] - runs[i + 1][1] + step >= 2.0 + 24.0 + 3.0 + 2.0 - step
                # all-red: every link of the junction red for 2 s after the arterial yellow
                all_red = [s for t, s in states if end < t <= end + 2.0 - step]
                assert all_red and all(set(s[tls]) == {"r"} for s in all_red)


def test_j2_offset_gives_eastbound_green_wave(sumo_run):
    states, _, step = sumo_run

    def green_onsets(tls):
        runs = _runs(states, tls, 11)  # w_Jk_0 -> Jk_e_0, eastbound straight
        return [r[1] for i, r in enumerate(runs) if i > 0 and r[0] == SignalState.GREEN]

    j1, j2 = green_onsets("J1"), green_onsets("J2")
    assert j1 and j2
    travel_s = 600.0 / ARTERIAL_MPS  # 30.9 s
    for t1 in j1:  # J2 turns green one arterial travel time after J1
        assert min(t2 - t1 for t2 in j2 if t2 > t1) == pytest.approx(travel_s, abs=0.5 + step)


def test_trucks_in_the_first_minute(sumo_run):
    _, trucks, _ = sumo_run
    early = {vid: info for vid, info in trucks.items() if info[0] <= 60.0}
    assert early, "no truck in the first simulated minute"
    assert all(length == pytest.approx(12.0) for _, _, length in early.values())
    lanes = {lane.rpartition("_")[0] for _, lane, _ in early.values()}
    assert {"W_J1", "E_J2"} <= lanes  # both arterial directions


def _episode(duration_s, **ego):
    spec = EpisodeSpec(
        scene="arterial",
        agent="stop_line",
        perception="truth",
        seed=0,
        duration_s=duration_s,
        ego=EgoOverride(**ego),
    )
    return build(spec).run()


def test_stop_line_agent_stops_for_the_far_red_at_j1():
    """The scene's ego (departing at 40 s) meets J1's yellow about 270 m out and stops for the red."""
    result = _episode(40.0)
    s = result.summary
    assert s["red_violations"] == 0 and s["amber_violations"] == 0 and s["collisions"] == 0
    assert s["stopped_correctly"] == 1
    (stop,) = [e for e in s["events"] if e["kind"] == "stopped_correctly"]
    assert stop["tls_id"] == "J1" and stop["state"] == "RED"
    first = result.records[0]
    assert first.stop_distance_m >= 500.0
    last = result.records[-1]
    assert last.speed_mps < 0.1 and 0.0 < last.stop_distance_m < 60.0  # standing before the line


def test_green_wave_through_both_junctions():
    """Departing at 0 s the ego meets green at J1 (about 28 s) and at J2 (about 59 s): no stop."""
    s = _episode(65.0, depart_s=0.0).summary
    assert s["red_violations"] == 0 and s["amber_violations"] == 0 and s["collisions"] == 0
    assert s["stopped_correctly"] == 0 and s["false_stops"] == 0
    crossed = {e["tls_id"] for e in s["events"] if e["kind"] == "crossed"}
    assert crossed == {"J1", "J2"}
