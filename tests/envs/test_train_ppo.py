"""CleanRL-style smoke test: the real ``agents/train_ppo.py`` on a tiny budget, end to end."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def test_train_ppo_script_smoke(tmp_path):
    out = tmp_path / "policy"
    cmd = [
        sys.executable,
        str(ROOT / "agents" / "train_ppo.py"),
        "--timesteps",
        "128",
        "--n-envs",
        "1",
        "--n-steps",
        "64",
        "--eval-episodes",
        "1",
        "--eval-time-limit",
        "2",
        "--checkpoint-every",
        "64",
        "--out",
        str(out),
        "--runs",
        str(tmp_path / "runs"),
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=1800, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads((out / "eval.json").read_text())
    assert set(report["summary"]) == {"ppo", "ignore_lights", "stop_line"}
    assert report["train"]["timesteps"] >= 128 and "| ppo |" in (out / "eval.md").read_text()
    assert sorted(p.name for p in (tmp_path / "runs" / "checkpoints").iterdir()) == ["ppo_128.zip", "ppo_64.zip"]

    from tlsim.envs.policy import MlpPolicy, features, to_acceleration

    policy = MlpPolicy(out)
    state = {
        "speed": [10.0],
        "acceleration": [0.0],
        "stop_distance": [40.0],
        "signal": np.eye(6)[0],
        "signal_confidence": [0.9],
        "signal_age": [0.0],
        "leader_gap": [1000.0],
        "leader_speed": [0.0],
        "speed_limit": [13.9],
        "time": [3.0],
    }
    assert -6.0 <= to_acceleration(policy(features({k: np.asarray(v, np.float32) for k, v in state.items()}))) <= 3.0
