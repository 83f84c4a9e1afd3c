"""The committed PPO policy (models/ppo_stop) as a tlsim.run agent."""

import numpy as np
import pytest

from tlsim.envs.policy import FEATURE_NAMES, features, to_acceleration
from tlsim.errors import ConfigError, TlsimError
from tlsim.loop import EpisodeSpec, build
from tlsim.planning import Observation, load_agent
from tlsim.signals import SignalState as S


def _drive(agent, seed):
    spec = EpisodeSpec(scene="cross4", agent="ppo", perception="noisy", seed=seed, duration_s=6.0)
    result = build(spec, agent=agent).run()
    return np.array([(r.t_s, r.x_m, r.y_m, r.speed_mps, r.accel_mps2) for r in result.records])


def test_committed_ppo_agent_drives_deterministically():
    agent = load_agent("ppo")  # the loader tlsim.run --agent uses
    assert agent.name == "ppo" and not agent.wants_ground_truth
    a, b = _drive(agent, 3), _drive(agent, 3)
    assert len(a) > 80 and np.array_equal(a, b)
    assert np.all(a[:, 3] >= 0) and np.all((a[:, 4] >= -6.0 - 1e-9) & (a[:, 4] <= 3.0 + 1e-9))


def test_ppo_agent_acts_on_planner_observations():
    agent = load_agent("ppo")
    agent.reset()
    obs = Observation(10.0, 12.0, 0.0, 25.0, S.RED, 0.9, 0.0, None, None, 13.89)
    assert agent.act(obs) < 0  # a red line 25 m ahead at 12 m/s: it brakes
    assert features(
        {
            "speed": [1.0],
            "acceleration": [0.0],
            "stop_distance": [1000.0],
            "signal": np.eye(6)[3],
            "signal_confidence": [1.0],
            "signal_age": [0.0],
            "leader_gap": [1000.0],
            "leader_speed": [0.0],
            "speed_limit": [13.9],
            "time": [0.0],
        }
    ).shape == (len(FEATURE_NAMES),)
    assert (to_acceleration(-1.0), to_acceleration(0.0), to_acceleration(1.0), to_acceleration(7.0)) == (
        -6.0,
        0.0,
        3.0,
        3.0,
    )


def test_missing_policy_is_a_clear_error(tmp_path):
    with pytest.raises(TlsimError, match="agents/train_ppo.py"):
        load_agent("ppo", policy=str(tmp_path))
    assert issubclass(ConfigError, TlsimError)


def _train_script():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "agents" / "train_ppo.py"
    spec = importlib.util.spec_from_file_location("train_ppo", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)  # not __main__: defines its functions, trains nothing
    return mod


def test_committed_ppo_meets_its_stated_targets_and_reproduces():
    import json
    from pathlib import Path

    report = json.loads((Path(__file__).resolve().parents[2] / "models" / "ppo_stop" / "eval.json").read_text())
    s = report["summary"]
    assert s["ppo"]["episodes"] == s["stop_line"]["episodes"] == s["ignore_lights"]["episodes"] >= 16
    assert s["ppo"]["red_violations"] < s["ignore_lights"]["red_violations"]
    assert s["ppo"]["mean_score"] >= s["stop_line"]["mean_score"] - 0.1  # the margin the card states
    # the figures are this policy's: two of the evaluation episodes, driven again, give the same judge figures
    script = _train_script()
    episodes = script.eval_episodes(2, report["episodes"][0]["seed"], report["eval_time_limit_s"])
    rows = script.evaluate(load_agent("ppo"), episodes)
    for row, committed in zip(rows, report["per_episode"]["ppo"]):
        for key in ("score", "red_violations", "stopped_correctly", "collisions"):
            assert row[key] == pytest.approx(committed[key], abs=1e-9), key
