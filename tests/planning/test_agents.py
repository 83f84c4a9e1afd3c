import pytest

from tlsim.errors import TlsimError
from tlsim.planning import Observation, load_agent
from tlsim.signals import SignalState as S


def obs(state, d, v, leader=None, yellow_s=None, a=0.0):
    return Observation(0.0, v, a, d, state, 1.0, 0.0, leader, 0.0 if leader else None, 13.89, yellow_s)


def test_reference_agents_load():
    for name in ("stop_line", "oracle", "ignore_lights"):
        agent = load_agent(name)
        assert agent.name == name
    assert load_agent("oracle").wants_ground_truth and not load_agent("stop_line").wants_ground_truth


def test_stop_line_decisions():
    a = load_agent("stop_line")
    assert a.act(obs(S.GREEN, 40.0, 10.0)) > 0
    assert a.act(obs(S.RED, 20.0, 10.0)) < -2.0  # brakes for red
    a.reset()
    assert a.act(obs(S.YELLOW, 15.0, 13.0)) > -1.0  # dilemma zone: goes
    a.reset()
    assert a.act(obs(S.YELLOW, 80.0, 13.0)) < 0.0  # can stop: stops
    assert a.act(obs(S.UNKNOWN, 10.0, 8.0)) < -2.0  # unknown: conservative
    assert load_agent("ignore_lights").act(obs(S.RED, 10.0, 10.0)) > 0
    assert a.act(obs(S.GREEN, 60.0, 10.0, leader=8.0)) < -1.0  # follows the leader


@pytest.mark.parametrize("state", [S.UNKNOWN, S.OFF, S.RED])
def test_stop_line_does_not_creep_over_the_line_when_slow_inside_the_margin(state):
    # 1.2 m before the line (inside the 1.5 m margin) at 0.8 m/s it can still stop: it must brake,
    # not roll on as if committed.
    a = load_agent("stop_line")
    assert a.act(obs(state, 1.2, 0.8)) < -0.2
    assert a.act(obs(state, 0.3, 0.0)) <= 0.0  # waiting at the line: stays


@pytest.mark.parametrize("v", [0.0, 0.5])
def test_a_standing_car_shown_yellow_before_the_line_stays_stopped(v):
    # cross4 seed 105: standing 1.1 m before the line (inside the 1.5 m margin) on red, a YELLOW
    # misread made the old rule (distance less the margin) decide "cannot stop" and go.
    a = load_agent("stop_line")
    a.act(obs(S.RED, 1.1, v))
    for _ in range(5):
        assert a.act(obs(S.YELLOW, 1.1, v)) <= 0.0


def test_the_yellow_decision_uses_the_distance_to_the_line_itself():
    # 13 m/s: v t_r + v^2 / (2 b_comf) = 41.2 m. At 42 m it can stop before the line itself.
    a = load_agent("stop_line")
    assert a.act(obs(S.YELLOW, 42.0, 13.0)) < 0.0
    a.reset()
    assert a.act(obs(S.YELLOW, 40.0, 13.0)) > -1.0  # inside the dilemma zone: goes


def test_bad_agents(tmp_path):
    with pytest.raises(TlsimError, match="not found"):
        load_agent("nope")
    f = tmp_path / "x.py"
    f.write_text("raise RuntimeError('boom')\n")
    with pytest.raises(TlsimError, match="boom"):
        load_agent(str(f))
    f.write_text("X = 1\n")
    with pytest.raises(TlsimError, match="make_agent"):
        load_agent(str(f))


def test_stop_line_does_not_go_at_yellow_when_it_cannot_clear_before_red():
    # The released-stack search's trial 22: 13.9 m/s, 41.7 m from the line at the first YELLOW
    # read, cross4's 3.0 s yellow. It cannot stop comfortably (it needs 46 m), so the yellow rule
    # says go; but at 13.9 m/s the line is 3.0 s away and the yellow (less the 0.4 s lag
    # allowance) ends first: it must stop, which b_max (16 m) allows.
    a = load_agent("stop_line")
    assert a.act(obs(S.YELLOW, 41.7, 13.9)) > -1.0  # the map does not know the yellow: goes
    a.reset()
    assert a.act(obs(S.YELLOW, 41.7, 13.9, yellow_s=3.0)) < -2.0  # stops
    assert a.act(obs(S.YELLOW, 35.0, 13.0, yellow_s=3.0)) < -2.0  # and keeps its decision
    a.reset()
    assert a.act(obs(S.YELLOW, 41.7, 13.9, yellow_s=4.0)) > -1.0  # a 4 s yellow: it clears in time
    a.reset()
    assert a.act(obs(S.YELLOW, 20.0, 13.9, yellow_s=3.0)) > -1.0  # near the line: goes
    a.reset()
    # tjunction_yellow_inside_dilemma: 30.5 m at 11.9 m/s, accelerating at 1.3 m/s^2 towards the
    # 13.89 m/s limit, reaches the line in 2.3 s (2.6 s at constant speed) with 2.6 s of the
    # yellow left: it goes, as before.
    assert a.act(obs(S.YELLOW, 30.5, 11.9, yellow_s=3.0, a=1.3)) > -1.0
    a.reset()
    assert a.act(obs(S.YELLOW, 32.0, 11.9, yellow_s=3.0)) < -2.0  # not accelerating: 2.7 s, stops
    a.reset()
    # Neither a stop at b_max (16.1 m) nor a clear in time: committed, it goes.
    assert a.act(obs(S.YELLOW, 15.0, 13.9, yellow_s=0.5)) > -1.0
    a.reset()
    lag = load_agent("stop_line", yellow_lag_s=0.0)
    assert lag.act(obs(S.YELLOW, 41.0, 13.9, yellow_s=3.0)) > -1.0  # 2.95 s to the line: clears


def test_time_to_reach():
    from tlsim.planning.stop_line import time_to_reach

    assert time_to_reach(30.0, 10.0, 0.0, 13.89) == pytest.approx(3.0)
    assert time_to_reach(30.0, 10.0, 2.0, 30.0) == pytest.approx((220.0**0.5 - 10.0) / 2.0)
    # 1 s to the 12 m/s limit covering 11 m, then 19 m at 12 m/s.
    assert time_to_reach(30.0, 10.0, 2.0, 12.0) == pytest.approx(1.0 + 19.0 / 12.0)


def _stop_at_red(d0_m, v0_mps, dt_s=1 / 15):
    """A point mass driven by stop_line at RED, stepped as the ego is (position first, no reversing):
    -> (commanded-and-applied accelerations [m/s^2], final distance to the line [m])."""
    a = load_agent("stop_line")
    d, v, applied = d0_m, v0_mps, []
    for _ in range(int(30 / dt_s)):
        acc = max(-8.0, min(3.0, a.act(obs(S.RED, d, v))))
        if v + acc * dt_s < 0.0:
            acc = -v / dt_s
        d, v = d - v * dt_s, max(0.0, v + acc * dt_s)
        applied.append(acc)
    return applied, d


@pytest.mark.parametrize("d0, v0", [(30.0, 6.0), (30.0, 12.0), (40.0, 9.0), (55.0, 14.0), (70.0, 12.0)])
def test_a_comfortable_stop_at_red_ends_without_a_hard_brake(d0, v0):
    # The released-stack search saw -4.3 to -7.7 m/s^2 in the last step of most stops: at 15 Hz
    # the kinematic floor reached the stopping point still crawling, and b_max ended it.
    from tlsim.judge.schema import JudgeConfig

    applied, d = _stop_at_red(d0, v0)
    assert min(applied) > -JudgeConfig().hard_brake_mps2
    assert 1.4 <= d <= 1.6  # the bumper stands at the 1.5 m margin, before the line


def test_at_the_margin_a_slow_car_brakes_comfortably_and_stops_before_the_line():
    # The search's trial 22 (cross4): 1.0 m/s with 0.1 m to the 1.5 m margin was -7.8 m/s^2.
    a = load_agent("stop_line")
    assert a.act(obs(S.RED, 1.6, 1.0)) == pytest.approx(-3.0)  # b_comf: stops 0.17 m on
    assert a.act(obs(S.RED, 1.5, 0.4)) == pytest.approx(-3.0)
    # too fast for b_comf to stop before the line: it brakes as hard as the stop needs
    assert a.act(obs(S.RED, 4.0, 5.0)) < -4.0
