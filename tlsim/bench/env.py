"""Env steps/s: ``state`` observations with the truth and the noisy model, and ``camera`` with ViTLR-3.

The camera mode runs ViTLR-3 on ``int8`` with the pipelined loop (the headline figure), and, in
the same run, sequentially and on the ``rknn`` simulator (the figure before the pipelined loop).
``second_env_*``: what a second env in the same process costs (its SUMO runs through TraCI
while the first env holds libsumo), steps/s and reset seconds, against the first env's.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

import tlsim  # noqa: F401  (registers tlsim/TrafficLight-v0)
from tlsim.errors import TlsimError


def _steps_per_s(config: dict, steps: int, seed: int, env=None) -> float:
    """Steps/s of a fresh env (closed after), or of ``env`` (left open)."""
    own = env is None
    env = gym.make("tlsim/TrafficLight-v0", config=config) if own else env
    env.reset(seed=seed)
    action = np.array([0.5], np.float32)
    n, t0 = 0, time.perf_counter()
    while n < steps:
        _, _, term, trunc, _ = env.step(action)
        n += 1
        if term or trunc:
            env.reset(seed=seed + n)
    rate = n / (time.perf_counter() - t0)
    if own:
        env.close()
    return rate


def _reset_s(env, seed: int, resets: int = 5) -> float:
    t0 = time.perf_counter()
    for i in range(resets):
        env.reset(seed=seed + i)
    return (time.perf_counter() - t0) / resets


def second_env_costs(config: dict, steps: int, seed: int) -> dict:
    """Steps/s and reset time [s] of a first env (libsumo) and of a second one opened beside it (TraCI)."""
    first = gym.make("tlsim/TrafficLight-v0", config=config)
    try:
        first_reset = _reset_s(first, seed)
        first_rate = _steps_per_s(config, steps, seed, env=first)
        second = gym.make("tlsim/TrafficLight-v0", config=config)
        try:
            second_reset = _reset_s(second, seed)
            engine = second.unwrapped.loop.session.engine
            second_rate = _steps_per_s(config, steps, seed, env=second)
        finally:
            second.close()
    finally:
        first.close()
    return {
        "first_env_steps_per_s": round(first_rate, 1),
        "second_env_steps_per_s": round(second_rate, 1),
        "second_env_engine": engine,
        "second_over_first_steps": round(second_rate / first_rate, 3),
        "first_env_reset_s": round(first_reset, 3),
        "second_env_reset_s": round(second_reset, 3),
    }


#: The camera-mode configurations: (figure name, backend, pipeline). The first is the headline;
#: the others are its baselines, measured in the same run.
CAMERA_RUNS = (
    ("camera_vitlr", "int8", "auto"),
    ("camera_vitlr_sequential", "int8", "off"),
    ("camera_vitlr_rknn_sequential", "rknn", "off"),
)


def bench_env(steps: int = 2000, seed: int = 0) -> dict:
    out = {
        "state_truth_steps_per_s": round(_steps_per_s({"perception": "truth", "time_limit_s": 60.0}, steps, seed), 1),
        "state_noisy_steps_per_s": round(_steps_per_s({"perception": "noisy", "time_limit_s": 60.0}, steps, seed), 1),
    }
    two = second_env_costs({"perception": "noisy", "time_limit_s": 60.0}, steps, seed)
    out.update({f"state_noisy_{k}": v for k, v in two.items()})
    for name, backend, pipeline in CAMERA_RUNS:
        config = {
            "perception": "vitlr3",
            "backend": backend,
            "pipeline": pipeline,
            "observation": {"type": "camera"},
            "time_limit_s": 60.0,
        }
        try:
            out[f"{name}_steps_per_s"] = round(_steps_per_s(config, max(steps // 10, 60), seed), 1)
        except TlsimError as err:
            out[f"{name}_steps_per_s"] = None
            out[f"{name}_unavailable"] = str(err)
    base = out.get("camera_vitlr_rknn_sequential_steps_per_s")
    if out.get("camera_vitlr_steps_per_s") and base:
        out["camera_vitlr_over_rknn_sequential"] = round(out["camera_vitlr_steps_per_s"] / base, 2)
    return out
