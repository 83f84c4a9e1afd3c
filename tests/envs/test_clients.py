"""TrafficLight-v0 under the clients planner engineers use: SB3's vector envs and callbacks, any seed, costs."""

import importlib.util
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import tlsim  # noqa: F401  (registers the env)

ROOT = Path(__file__).resolve().parents[2]
FAST = {"perception": "truth", "time_limit_s": 12.0}


def make(**config):
    return gym.make("tlsim/TrafficLight-v0", config={**FAST, **config})


def load_agent(name: str):
    spec = importlib.util.spec_from_file_location(f"agent_{name}", ROOT / "agents" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.make_agent()


def test_sb3_subproc_vec_env_spawn_with_default_seeding():
    """SB3 seeds each env from [0, 2**32); SUMO's --seed stops at 2**31 - 1.

    A spawned worker starts a fresh interpreter: the id's ``tlsim:`` prefix makes gymnasium import
    tlsim there (a script with ``import tlsim`` at its top works too, since spawn re-imports it).
    """
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(
        "tlsim:tlsim/TrafficLight-v0",
        n_envs=2,
        vec_env_cls=SubprocVecEnv,
        vec_env_kwargs={"start_method": "spawn"},
        env_kwargs={"config": FAST},
    )
    try:
        venv.seed(2**32 - 2)  # what SB3 does with a large seed: env i gets seed + i
        obs = venv.reset()
        assert obs["speed"].shape == (2, 1)
        for _ in range(5):
            obs, rewards, dones, infos = venv.step(np.full((2, 1), 0.5, np.float32))
        assert np.all(np.isfinite(rewards)) and all("cost" in i for i in infos)
    finally:
        venv.close()


def test_sb3_eval_callback_train_and_eval_env_in_one_process():
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.monitor import Monitor

    train, evaluation = make(), Monitor(make())
    try:
        callback = EvalCallback(evaluation, n_eval_episodes=1, eval_freq=128, deterministic=True, verbose=0)
        model = PPO("MultiInputPolicy", train, n_steps=128, batch_size=64, n_epochs=1, seed=0, verbose=0, device="cpu")
        model.learn(total_timesteps=256, callback=callback)
        assert model.num_timesteps >= 256 and callback.n_calls >= 256
        assert np.isfinite(callback.last_mean_reward) and np.isfinite(callback.best_mean_reward)
    finally:
        train.close()
        evaluation.close()


def _episode(env, seed, steps=90):
    obs, info = env.reset(seed=seed)
    out = [np.concatenate([obs[k] for k in sorted(obs)])]
    for i in range(steps):
        obs, reward, term, trunc, _ = env.step(np.array([1.0 if i < 45 else -1.0], np.float32))
        out.append(np.concatenate([obs[k] for k in sorted(obs)] + [np.array([reward], np.float32)]))
        if term or trunc:
            break
    return np.concatenate(out), info


@pytest.mark.parametrize("seed", [2**31, 2**32 - 1, 2**63])
def test_large_seeds_work_and_repeat(seed):
    env = make(perception="noisy")
    try:
        first, info = _episode(env, seed, steps=30)
        again, _ = _episode(env, seed, steps=30)
        assert info["seed"] == seed and np.array_equal(first, again)
    finally:
        env.close()


def test_same_seed_same_episode_on_libsumo_and_traci():
    """Two envs in one process: the first holds libsumo, the second runs SUMO through TraCI."""
    a, b = make(perception="noisy"), make(perception="noisy")
    try:
        a.reset(seed=11)
        b.reset(seed=11)
        engines = (a.unwrapped.loop.session.engine, b.unwrapped.loop.session.engine)
        assert engines == ("libsumo", "traci")
        steps_a, steps_b = [], []
        for i in range(120):
            act = np.array([1.5 if i < 60 else -2.0], np.float32)
            for env, steps in ((a, steps_a), (b, steps_b)):
                obs, reward, *_, info = env.step(act)
                steps.append((np.concatenate([obs[k] for k in sorted(obs)]), reward, info["judge"]["score"]))
        assert all(np.array_equal(x[0], y[0]) and x[1:] == y[1:] for x, y in zip(steps_a, steps_b))
    finally:
        a.close()
        b.close()


def test_cost_is_one_on_a_planted_red_violation_and_zero_on_a_clean_stop():
    """cross4's scene ego arrives at red: the signal-blind agent runs it, stop_line stops."""
    for name in ("ignore_lights", "stop_line"):
        env = make(time_limit_s=40.0)
        agent = load_agent(name)
        agent.reset()
        try:
            env.reset(seed=1)
            by_event = {}
            while True:
                accel = agent.act(env.unwrapped.last_observation)
                _, _, term, trunc, info = env.step(np.array([accel], np.float32))
                assert info["cost"] == pytest.approx(sum(info["costs"].values())) and info["cost"] >= 0
                for e in info["events"]:
                    by_event[e["kind"]] = info
                if term or trunc:
                    break
        finally:
            env.close()
        if name == "ignore_lights":
            red = by_event["red_violation"]
            assert red["cost"] == pytest.approx(1.0) and red["costs"]["red_violation"] == 1.0
        else:
            assert "red_violation" not in by_event
            assert by_event["stopped_correctly"]["cost"] == 0.0


def test_cost_weights_are_checked():
    from tlsim.errors import ConfigError

    with pytest.raises(ConfigError, match="cost.collision"):
        make(cost={"collision": -1.0})
    with pytest.raises(ConfigError, match="unknown key 'cost.speeding'"):
        make(cost={"speeding": 1.0})
