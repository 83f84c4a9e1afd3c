"""Behaviour cloning (DAgger) warm start for PPO: the action map's inverse, returns, and a real fit."""

import gymnasium as gym
import numpy as np
import pytest

import tlsim  # noqa: F401  (registers the env)
from tlsim.envs.imitation import actor_fn, collect, discounted, fit_policy, unit_action
from tlsim.envs.policy import PolicyFeatures, UnitAction, to_acceleration
from tlsim.planning import load_agent


def test_unit_action_inverts_the_action_map():
    for a in (-6.0, -4.5, -0.3, 0.0, 1.2, 3.0):
        assert to_acceleration(unit_action(a)) == pytest.approx(a)
    assert unit_action(-9.0) == -1.0 and unit_action(7.0) == 1.0


def test_discounted_reward_to_go():
    assert np.allclose(discounted(np.array([1.0, 0.0, 2.0]), 0.5), [1.5, 1.0, 2.0])
    assert discounted(np.zeros(0), 0.9).shape == (0,)


def _make(rank):
    config = {"scene": "cross4", "perception": "noisy", "time_limit_s": 8.0, "ego": "scene" if rank == 0 else "random"}
    return UnitAction(PolicyFeatures(gym.make("tlsim/TrafficLight-v0", config=config)))


def test_dagger_collects_expert_labels_and_the_clone_fits_them():
    from stable_baselines3.common.policies import ActorCriticPolicy

    expert = load_agent("stop_line")
    demos = collect(_make, expert, [(0, 3), (1, 4)], gamma=0.99)
    n = len(demos.actions)
    assert demos.obs.shape == (n, 17) and demos.returns.shape == (n,) and (demos.driver == 0).all()
    assert len(demos.episodes) == 2 and sum(e["steps"] for e in demos.episodes) == n
    assert np.all(np.abs(demos.actions) <= 1.0) and np.isfinite(demos.returns).all()
    # the expert drove: replaying its labels through the same seed reproduces the episode
    again = collect(_make, expert, [(0, 3), (1, 4)], gamma=0.99)
    assert np.array_equal(again.obs, demos.obs) and np.array_equal(again.actions, demos.actions)

    env = _make(0)
    policy = ActorCriticPolicy(
        env.observation_space, env.action_space, lambda _: 1e-3, net_arch={"pi": [64, 64], "vf": [64, 64]}
    )
    env.close()
    fit = fit_policy(policy, demos, epochs=40, batch=64, lr=3e-3, value_from_round=0)
    assert fit["last"]["actor_mse"] < 0.5 * fit["first"]["actor_mse"]
    assert fit["last"]["value_mse"] < fit["first"]["value_mse"]
    clone = actor_fn(policy)
    err = np.mean([(clone(x) - y) ** 2 for x, y in zip(demos.obs, demos.actions)])
    assert err == pytest.approx(fit["last"]["actor_mse"], rel=0.5, abs=0.02)

    # a DAgger round: the clone drives, the expert still labels every visited state
    dagger = collect(_make, expert, [(0, 3)], gamma=0.99, learner=clone, round_index=1)
    assert (dagger.driver == 1).all() and dagger.episodes[0]["round"] == 1
    merged = demos.extend(dagger)
    assert len(merged.actions) == n + len(dagger.actions) and (merged.driver[n:] == 1).all()
