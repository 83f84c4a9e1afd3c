import math

import pytest

from tlsim.errors import ConfigError, NetworkError, TrafficError
from tlsim.scenes import load_scene
from tlsim.seeding import sumo_seed
from tlsim.signals import SignalState
from tlsim.traffic import SessionConfig, TrafficSession


@pytest.fixture(scope="module")
def cross4():
    return load_scene("cross4")


def _trajectories(scene, seed, steps=600):
    out = []
    with TrafficSession(scene, SessionConfig(seed=seed)) as s:
        for _ in range(steps):
            s.step()
        for _ in range(60):
            s.step()
            out.append(tuple((v.id, round(v.x_m, 6), round(v.y_m, 6), round(v.speed_mps, 6)) for v in s.vehicles()))
    return out


def test_same_seed_same_trajectories(cross4):
    a = _trajectories(cross4, seed=7)
    b = _trajectories(cross4, seed=7)
    assert a == b and len(a[-1]) > 5


def test_different_seed_different_trajectories(cross4):
    assert _trajectories(cross4, seed=1) != _trajectories(cross4, seed=2)


def test_step_length_and_restart(cross4):
    s = TrafficSession(cross4, SessionConfig(seed=3))
    s.start()
    try:
        assert s.step_length_s == pytest.approx(1 / 15, abs=1e-3)
        for _ in range(30):
            s.step()
        assert s.time_s == pytest.approx(30 * s.step_length_s)
        s.restart(seed=4)
        assert s.time_s == 0.0 and s.config.seed == 4
        s.step()
        assert s.running
    finally:
        s.close()
    assert not s.running
    s.close()  # twice is fine


def test_second_session_runs_on_traci_with_the_same_results(cross4):
    """libsumo holds one simulation per process; a second concurrent one runs through TraCI."""
    with TrafficSession(cross4, SessionConfig(seed=5)) as a, TrafficSession(cross4, SessionConfig(seed=5)) as b:
        assert (a.engine, b.engine) == ("libsumo", "traci")
        for _ in range(450):
            a.step()
            b.step()
        va = [(v.id, v.x_m, v.y_m, v.speed_mps, v.lane_id) for v in a.vehicles()]
        vb = [(v.id, v.x_m, v.y_m, v.speed_mps, v.lane_id) for v in b.vehicles()]
        assert va == vb and len(va) > 5
        assert a.all_tls_states() == b.all_tls_states()
    assert a.engine is None and b.engine is None
    with TrafficSession(cross4) as c:  # libsumo is free again
        assert c.engine == "libsumo"


def test_forced_libsumo_while_taken_is_named(cross4):
    with TrafficSession(cross4):
        with pytest.raises(TrafficError, match="holds libsumo"):
            TrafficSession(cross4, SessionConfig(engine="libsumo")).start()
        with TrafficSession(cross4, SessionConfig(engine="traci")) as t:
            assert t.engine == "traci" and t.step() > 0


@pytest.mark.parametrize("engine", ["libsumo", "traci"])
def test_rejected_option_is_named_not_the_network(cross4, engine):
    cfg = SessionConfig(extra_args=("--time-to-teleport", "soon"), engine=engine)
    with pytest.raises(NetworkError, match="time-to-teleport") as err:
        TrafficSession(cross4, cfg).start()
    assert "network and route files" not in str(err.value)


@pytest.mark.parametrize("seed", [2**31, 2**32 - 1, 2**63])
def test_any_seed_maps_into_sumo_range(cross4, seed):
    s = TrafficSession(cross4, SessionConfig(seed=seed))
    sumo = int(s.command_line()[s.command_line().index("--seed") + 1])
    assert 0 <= sumo < 2**31 and sumo == sumo_seed(seed)
    with s:
        s.step()


def test_small_seeds_keep_their_value():
    assert [sumo_seed(x) for x in (0, 1, 105, 2**31 - 1)] == [0, 1, 105, 2**31 - 1]
    assert sumo_seed(2**31) != sumo_seed(2**31 + 1)
    with pytest.raises(ConfigError, match="integer >= 0"):
        sumo_seed(-1)


def test_signal_states_per_link(cross4):
    with TrafficSession(cross4, SessionConfig(traffic=False)) as s:
        assert s.tls_ids() == ["C"]
        states = s.link_states("C")
        assert len(states) == 16 and len(s.controlled_links("C")) == 16
        # NS through + right is green at t=0, the NS left arrow and all EW links are red
        assert states[1] == SignalState.GREEN and states[3] == SignalState.RED and states[5] == SignalState.RED
        assert s.link_state("C", 1) == SignalState.GREEN


def test_vehicle_states_have_type_dims(cross4):
    with TrafficSession(cross4, SessionConfig(seed=0)) as s:
        seen = {}
        for _ in range(2000):
            s.step()
            for v in s.vehicles():
                seen[v.type_id] = v
            if {"car", "truck", "bus", "van"} <= set(seen):
                break
        assert seen["truck"].height_m == pytest.approx(3.8) and seen["bus"].height_m == pytest.approx(3.2)
        v = seen["car"]
        assert v.length_m == pytest.approx(4.5) and math.isfinite(v.yaw_rad) and v.lane_id


def test_external_ego_reacts_and_reports_next_signal(cross4):
    """The ego is driven from outside and then stands still; SUMO traffic brakes behind it."""
    ego = cross4.spec.ego
    with TrafficSession(cross4, SessionConfig(seed=0), ego=ego) as s:
        while not s.ego_present():
            s.step()
        st = s.ego_state()
        x, y, yaw = st.x_m, st.y_m, st.yaw_rad
        assert s.ego_route == ["S_in", "N_out"]
        nxt = s.ego_next_signals()
        assert nxt and nxt[0].tls_id == "C" and nxt[0].link_index == 10
        assert nxt[0].distance_m == pytest.approx(286.4 - ego.depart_pos_m - 4.6, abs=6.0)
        y_hold = -150.0
        braked_behind = False
        for _ in range(1200):
            y = min(y_hold, y + 0.5)  # 7.5 m/s, then stop
            s.move_ego(x, y, yaw, 7.5 if y < y_hold else 0.0)
            s.step()
            follower = s.ego_follower(60.0)
            if y == y_hold and follower and follower[1] < 40.0 and follower[2] < 3.0:
                braked_behind = True
        st = s.ego_state()
        assert st.y_m == pytest.approx(y_hold, abs=0.05) and st.speed_mps < 0.1
        assert braked_behind, "SUMO traffic should brake behind the standing ego"
        nxt = s.ego_next_signals()
        assert nxt[0].distance_m == pytest.approx(y_hold * -1 - 13.6, abs=1.0)


def test_move_ego_rejects_nan(cross4):
    with TrafficSession(cross4, SessionConfig(seed=0), ego=cross4.spec.ego) as s:
        while not s.ego_present():
            s.step()
        with pytest.raises(TrafficError, match="x_m is nan"):
            s.move_ego(float("nan"), 0.0, 0.0, 1.0)


def test_bad_ego_lane_is_named(cross4):
    from dataclasses import replace

    bad = replace(cross4.spec.ego, start_lane="Q_in_9")
    with pytest.raises(Exception, match="Q_in_9"):
        TrafficSession(cross4, ego=bad).start()
    # the failed start released the process-wide slot
    with TrafficSession(cross4) as s:
        s.step()


def test_restart_after_close_with_a_pending_move(cross4):
    """Closing right after move_ego (as an env episode ending mid-step does) must not break the next start."""
    s = TrafficSession(cross4, SessionConfig(seed=0), ego=cross4.spec.ego).start()
    while not s.ego_present():
        s.step()
    st = s.ego_state()
    s.move_ego(st.x_m, st.y_m + 1.0, st.yaw_rad, 10.0)
    s.close()
    s.start()
    for _ in range(5):
        s.step()
    assert s.time_s == pytest.approx(5 * s.step_length_s)
    s.close()
