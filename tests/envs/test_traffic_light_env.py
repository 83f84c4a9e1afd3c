"""The gymnasium contract of tlsim/TrafficLight-v0, as a user would run it."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import tlsim  # noqa: F401  (registers the env)
from tlsim.errors import ConfigError, TlsimError

FAST = {"perception": "noisy", "time_limit_s": 20.0}


def make(**config):
    return gym.make("tlsim/TrafficLight-v0", config={**FAST, **config})


def test_registered_and_configurable():
    env = make(action={"type": "discrete"})
    assert isinstance(env.action_space, gym.spaces.Discrete) and env.action_space.n == 3
    env.close()
    with pytest.raises(ConfigError, match="unknown key 'rewardz'"):
        gym.make("tlsim/TrafficLight-v0", config={"rewardz": {}})
    with pytest.raises(ConfigError, match="reward.speed"):
        gym.make("tlsim/TrafficLight-v0", config={"reward": {"speed": 1.0}})


@pytest.mark.parametrize("perception", ["truth", "noisy"])
def test_check_env_state_mode(perception):
    env = make(perception=perception)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_check_env_camera_mode_and_render():
    env = gym.make(
        "tlsim/TrafficLight-v0",
        config={"perception": "noisy", "observation": {"type": "camera"}, "time_limit_s": 5.0},
        render_mode="rgb_array",
    )
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert obs["image"].shape == (384, 640, 3) and obs["image"].dtype == np.uint8 and obs["image"].mean() > 20
    obs, reward, term, trunc, info = env.step(np.array([1.0], np.float32))
    frame = env.render()
    assert frame.shape == (384, 900, 3) and frame.dtype == np.uint8
    assert set(info["rewards"]) >= {"progress", "comfort", "red_violation", "stopped_correctly"}
    env.close()


def _rollout(seed, steps=60):
    env = make()
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for k in range(steps):
        obs, reward, term, trunc, info = env.step(np.array([0.5 if k < 30 else -1.0], np.float32))
        out.append((obs, reward))
        if term or trunc:
            break
    env.close()
    return out


def _flat(rollout):
    flat = []
    for item in rollout:
        obs = item[0] if isinstance(item, tuple) else item
        flat.append(np.concatenate([np.ravel(v) for _, v in sorted(obs.items())]))
        if isinstance(item, tuple):
            flat.append(np.array([item[1]]))
    return np.concatenate(flat)


def test_same_seed_same_observations():
    assert np.array_equal(_flat(_rollout(7)), _flat(_rollout(7)))
    assert not np.array_equal(_flat(_rollout(7)), _flat(_rollout(8)))


def test_reward_breakdown_and_episode_end():
    env = make(time_limit_s=4.0, reward={"speeding": 0.1})
    env.reset(seed=0)
    total, steps, trunc = 0.0, 0, False
    while not trunc:
        _, reward, term, trunc, info = env.step(np.array([1.0], np.float32))
        assert reward == pytest.approx(sum(info["rewards"].values()))
        total += reward
        steps += 1
        assert not term
        assert ("selector" in info) == trunc  # the selector's figures come with the episode's end
    assert info["rewards"]["progress"] > 0 and 55 <= steps <= 65
    assert info["selector"]["false_go_frames"] == 0 and "green_start_delays_s" in info["selector"]
    over = env.unwrapped.loop.records[-1].speed_mps - env.unwrapped.last_observation.speed_limit_mps
    assert over > 0 and info["rewards"]["speeding"] == pytest.approx(-0.1 * over, rel=0.05)  # 13 m/s + 4 s at 1 m/s^2
    env.close()


def test_bad_actions():
    env = make()
    env.reset(seed=0)
    for bad in (
        np.array([np.nan], np.float32),
        np.array([np.inf], np.float32),
        np.array([1.0, 2.0], np.float32),
        "fast",
    ):
        with pytest.raises(TlsimError, match="finite"):
            env.step(bad)
    env.close()
    env = make(action={"type": "discrete"})
    env.reset(seed=0)
    with pytest.raises(TlsimError, match="Discrete"):
        env.step(3)
    env.close()


def test_out_of_range_actions_are_clipped():
    """Documented: a finite acceleration outside [-6, 3] m/s^2 is clipped, not refused."""
    env = make()
    env.reset(seed=0)
    env.step(np.array([100.0], np.float32))
    assert env.unwrapped.loop.records[-1].accel_mps2 == pytest.approx(3.0)
    env.step(np.array([-100.0], np.float32))
    assert env.unwrapped.loop.records[-1].accel_mps2 == pytest.approx(-6.0)
    env.close()


def test_observation_builder_and_last_observation():
    """The env's observation is :func:`state_observation` of the planner observation it exposes."""
    from tlsim.envs.traffic_light import state_observation

    env = make()
    obs, _ = env.reset(seed=2)
    for _ in range(3):
        planner = env.unwrapped.last_observation
        rebuilt = state_observation(planner, planner.t_s - float(obs["time"][0]))
        assert set(rebuilt) == set(obs)
        for key in obs:
            np.testing.assert_allclose(rebuilt[key], obs[key], atol=1e-4)
        obs, *_ = env.step(np.array([0.5], np.float32))
    env.close()


def test_random_ego_departure_is_seeded():
    config = {"ego": "random", "ego_depart_s": [0.0, 100.0], "time_limit_s": 5.0}
    departures = []
    for seed in (4, 4, 5):
        env = make(**config)
        env.reset(seed=seed)
        departures.append(env.unwrapped.last_observation.t_s)
        env.close()
    assert departures[0] == departures[1] != departures[2]
    with pytest.raises(ConfigError, match="ego_depart_s"):
        make(ego_depart_s=[50.0, 10.0])


def test_reset_recovers_after_a_sumo_error():
    env = make()
    env.reset(seed=0)
    env.unwrapped.loop.session.close()  # SUMO gone under the env, as after a crash
    with pytest.raises(TlsimError):
        env.step(np.array([0.0], np.float32))
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(np.array([0.0], np.float32))
    assert obs["speed"][0] >= 0
    env.close()


def test_async_vector_env():
    envs = gym.vector.AsyncVectorEnv([lambda: make() for _ in range(2)])
    obs, _ = envs.reset(seed=[1, 2])
    for _ in range(15):
        obs, rewards, term, trunc, infos = envs.step(np.full((2, 1), 0.5, np.float32))
    assert obs["speed"].shape == (2, 1) and np.all(np.isfinite(rewards))
    envs.close()


def test_ppo_smoke():
    from stable_baselines3 import PPO

    env = make(time_limit_s=10.0)
    model = PPO("MultiInputPolicy", env, n_steps=64, batch_size=32, n_epochs=1, seed=0, verbose=0, device="cpu")
    model.learn(total_timesteps=128)
    obs, _ = env.reset(seed=3)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    env.close()


def test_vitlr_perception_contract():
    """vitlr3: check_env passes once models/vitlr3 is deployed; until then reset names the missing model."""
    from tlsim.recognition.factory import MODELS_DIR

    env = make(perception="vitlr3", observation={"type": "camera"}, backend="onnx", time_limit_s=2.0)
    if (MODELS_DIR / "vitlr3" / "weights.pt").is_file():
        check_env(env.unwrapped, skip_render_check=True)
    else:
        with pytest.raises(TlsimError, match="vitlr3"):
            env.reset(seed=0)
    env.close()


def test_old_perception_names_are_aliases(capsys):
    """The env's old names still work for one version, each with a deprecation line, and mean the same."""
    for old, new in (("oracle", "truth"), ("noisy-oracle", "noisy")):
        a, b = make(perception=old), make(perception=new)
        assert a.unwrapped.config["perception"] == new
        assert np.array_equal(_flat(_rollout_env(a, 5)), _flat(_rollout_env(b, 5)))
    env = make(perception="vitlr", perception_backend="onnx")
    assert env.unwrapped.config["perception"] == "vitlr3" and env.unwrapped.config["backend"] == "onnx"
    env.close()
    err = capsys.readouterr().err
    assert "perception 'noisy-oracle'" in err and "use 'noisy'" in err and "'perception_backend'" in err
    with pytest.raises(ConfigError, match="unknown perception 'vitlr4'"):
        make(perception="vitlr4")


def _rollout_env(env, seed, steps=20):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, _ = env.step(np.array([0.5], np.float32))
        out.append((obs, reward))
    env.close()
    return out


def test_a_recognizer_file_as_perception():
    """The env takes a user's recognizer by path, with its arguments, like tlsim.run and suite cases."""
    from pathlib import Path

    tiny = Path(__file__).parents[1] / "recognition" / "plugins" / "tiny_recognizer.py"
    env = make(perception=str(tiny), perception_args={"score": 0.5}, time_limit_s=2.0)
    env.reset(seed=0)
    for _ in range(5):
        env.step(np.array([0.0], np.float32))
    loop = env.unwrapped.loop
    assert loop.world.frames and loop.sensing.recognizer.score == 0.5
    assert loop.sensing.recognizer.frames == 6  # the reset's observation and five steps
    env.close()
