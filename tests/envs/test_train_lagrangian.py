"""agents/train_lagrangian.py: PPO-Lagrangian on info["cost"], a short run."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_dual_update_rises_with_excess_cost_and_stays_non_negative():
    spec = importlib.util.spec_from_file_location("train_lagrangian", ROOT / "agents" / "train_lagrangian.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.dual_update(0.0, 1.0, 0.05, 0.5) == 0.475
    assert mod.dual_update(0.475, 0.05, 0.05, 0.5) == 0.475  # at the budget: unchanged
    assert mod.dual_update(0.1, 0.0, 0.05, 10.0) == 0.0  # under it: falls, floored at 0
    env = mod.LagrangianReward(
        __import__("gymnasium").make("tlsim/TrafficLight-v0", config={"perception": "truth"}), 2.0
    )
    env.reset(seed=0)
    _, shaped, *_, info = env.step([0.0])
    assert shaped == info_reward(info) - 2.0 * info["cost"]
    env.close()


def info_reward(info):
    return sum(info["rewards"].values())


def test_the_multiplier_follows_dual_ascent_on_the_logged_episode_costs(tmp_path):
    out = tmp_path / "lag"
    cmd = [sys.executable, str(ROOT / "agents" / "train_lagrangian.py"), "--timesteps", "256", "--n-steps", "128"]
    cmd += ["--perception", "truth", "--time-limit", "4", "--budget", "0", "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    history = json.loads((out / "lagrangian.json").read_text())["history"]
    assert history and all(h["episodes"] >= 1 and h["lambda"] >= 0 for h in history)
    lam = 0.0
    for h in history:  # the update rule, replayed from the logged costs
        lam = max(0.0, lam + 0.5 * (h["episode_cost_mean"] - 0.0))
        assert h["lambda"] == lam
    assert (out / "policy_sb3.zip").is_file()
