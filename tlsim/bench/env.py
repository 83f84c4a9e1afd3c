"""Env steps/s: ``state`` observations with the truth and the noisy model, and ``camera`` with ViTLR-3.

The camera mode runs ViTLR-3 on ``int8`` with the pipelined loop (the headline figure), and, in
the same run, sequentially and on the ``rknn`` simulator (the figure before the pipelined loop).
"""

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
