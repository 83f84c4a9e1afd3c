"""The committed PPO policy (models/ppo_stop) as a tlsim.run agent."""

import numpy as np
import pytest

from tlsim.envs.policy import FEATURE_NAMES, features, to_acceleration
from tlsim.errors import ConfigError, TlsimError
from tlsim.planning import Observation, load_agent
from tlsim.signals import SignalState as S


def _drive(agent, seed):
    from tlsim.envs.noise_model import NoisyOracle
    from tlsim.hdmap.map import HDMap
    from tlsim.loop import ClosedLoop
    from tlsim.scenes import load_scene

    scene = load_scene("cross4")
    oracle = NoisyOracle()
    oracle.reset(np.random.default_rng(seed))
    loop = ClosedLoop(scene, HDMap.from_scene(scene), agent, None, seed=seed, duration_s=6.0, signal_model=oracle)
    result = loop.run()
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
    assert features({"speed": [1.0], "acceleration": [0.0], "stop_distance": [1000.0], "signal": np.eye(6)[3],
                     "signal_confidence": [1.0], "signal_age": [0.0], "leader_gap": [1000.0], "leader_speed": [0.0],
                     "speed_limit": [13.9], "time": [0.0]}).shape == (len(FEATURE_NAMES),)
    assert (to_acceleration(-1.0), to_acceleration(0.0), to_acceleration(1.0), to_acceleration(7.0)) == (-6.0, 0.0, 3.0, 3.0)


def test_missing_policy_is_a_clear_error(tmp_path):
    with pytest.raises(TlsimError, match="agents/train_ppo.py"):
        load_agent("ppo", policy=str(tmp_path))
    assert issubclass(ConfigError, TlsimError)
