import pytest

from tlsim.errors import TlsimError
from tlsim.planning import Observation, load_agent
from tlsim.signals import SignalState as S


def obs(state, d, v, leader=None):
    return Observation(0.0, v, 0.0, d, state, 1.0, 0.0, leader, 0.0 if leader else None, 13.89)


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
