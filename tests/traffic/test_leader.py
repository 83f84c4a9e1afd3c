"""Scripted leaders in a real SUMO run: they run the light, or stop hard, as their behaviour says."""

from dataclasses import replace

import pytest

from tlsim.errors import ConfigError, SceneError, TrafficError
from tlsim.scenes import load_scene
from tlsim.traffic import SessionConfig, TrafficSession
from tlsim.traffic.leader import LEADER_ID, LeaderSpec


@pytest.fixture(scope="module")
def cross4():
    return load_scene("cross4")


def drive(scene, behaviour, depart_s, until_s=60.0, **kw):
    """The leader's (t, lane, speed, next signal state) each step; the ego stays put behind it."""
    ego = replace(scene.spec.ego, depart_s=depart_s)
    log = []
    cfg = SessionConfig(seed=0, traffic=False)
    with TrafficSession(scene, cfg, ego=ego, leader=LeaderSpec(behaviour=behaviour, gap_m=20, **kw)) as s:
        api = s._api
        while s.time_s < until_s:
            s.step()
            if LEADER_ID in api.vehicle.getIDList():
                nxt = api.vehicle.getNextTLS(LEADER_ID)
                state = nxt[0][3] if nxt else ""
                log.append((s.time_s, api.vehicle.getLaneID(LEADER_ID), api.vehicle.getSpeed(LEADER_ID), state))
    return log


def entry_state(log):
    """The signal state the leader last saw before entering the junction, or None if it never did."""
    before = ""
    for _, lane, _, state in log:
        if lane.startswith(":"):
            return before
        before = state or before
    return None


def test_runs_red_drives_through_the_red(cross4):
    assert entry_state(drive(cross4, "runs_red", 20.0)) == "r"
    assert entry_state(drive(cross4, "normal", 20.0)) is None  # a plain car stops there


def test_runs_yellow_goes_on_yellow_but_stops_at_red(cross4):
    assert entry_state(drive(cross4, "runs_yellow", 15.0)) in ("y", "Y")
    log = drive(cross4, "runs_yellow", 20.0)  # the red comes before it reaches the line
    assert entry_state(log) is None and min(v for _, _, v, _ in log) < 0.1


def test_stops_hard_brakes_at_the_yellow_onset_then_goes_on_green(cross4):
    log = drive(cross4, "stops_hard", 20.0, until_s=120.0, decel_mps2=7.0)
    onset = next(i for i, (_, _, _, st) in enumerate(log) if st in ("y", "Y"))
    dt = log[1][0] - log[0][0]
    drops = [(log[i][2] - log[i + 1][2]) / dt for i in range(onset, onset + 15)]
    assert max(drops) == pytest.approx(7.0, abs=0.3)  # braking at its decel, not SUMO's comfortable one
    stop = next(i for i in range(onset, len(log)) if log[i][2] < 0.1)
    assert (stop - onset) * dt < 3.0  # 14.5 m/s at 7 m/s^2: about 2.1 s
    assert entry_state(log) in ("g", "G")  # waited, and left on the next green


def test_bad_leaders_are_named(cross4):
    with pytest.raises(ConfigError, match="behaviour"):
        LeaderSpec(behaviour="tailgates")
    with pytest.raises(ConfigError, match="gap_m"):
        LeaderSpec(gap_m=-5)
    far = TrafficSession(cross4, SessionConfig(traffic=False), ego=cross4.spec.ego, leader=LeaderSpec(gap_m=500))
    with pytest.raises(SceneError, match="smaller leader gap_m"):
        far.start()


def test_a_leader_sumo_refuses_is_named(cross4):
    close = TrafficSession(cross4, SessionConfig(traffic=False), ego=cross4.spec.ego, leader=LeaderSpec(gap_m=3))
    with pytest.raises(TrafficError, match="raise leader.gap_m"), close:
        for _ in range(400):
            close.step()
