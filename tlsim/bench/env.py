"""Env steps/s: ``state`` observations with ``oracle`` perception, and ``camera`` with ``vitlr``."""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import tlsim  # noqa: F401  (registers tlsim/TrafficLight-v0)
from tlsim.errors import TlsimError


def _steps_per_s(config: dict, steps: int, seed: int) -> float:
    env = gym.make("tlsim/TrafficLight-v0", config=config)
    env.reset(seed=seed)
    action = np.array([0.5], np.float32)
    n, t0 = 0, time.perf_counter()
    while n < steps:
        _, _, term, trunc, _ = env.step(action)
        n += 1
        if term or trunc:
            env.reset(seed=seed + n)
    rate = n / (time.perf_counter() - t0)
    env.close()
    return rate


def bench_env(steps: int = 2000, seed: int = 0) -> dict:
    out = {
        "state_truth_steps_per_s": round(_steps_per_s({"perception": "truth", "time_limit_s": 60.0}, steps, seed), 1),
        "state_noisy_steps_per_s": round(_steps_per_s({"perception": "noisy", "time_limit_s": 60.0}, steps, seed), 1),
    }
    try:
        out["camera_vitlr_steps_per_s"] = round(
            _steps_per_s(
                {"perception": "vitlr3", "observation": {"type": "camera"}, "time_limit_s": 60.0},
                max(steps // 20, 30),
                seed,
            ),
            1,
        )
    except TlsimError as err:
        out["camera_vitlr_steps_per_s"] = None
        out["camera_vitlr_unavailable"] = str(err)
    return out
