"""agents/train_rllib.py: PPO on RLlib with two env runners on a local Ray (make suite)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_rllib_ppo_trains_a_few_iterations_with_two_env_runners(tmp_path):
    out = tmp_path / "rllib"
    cmd = [sys.executable, str(ROOT / "agents" / "train_rllib.py"), "--iterations", "3", "--env-runners", "2"]
    cmd += ["--batch", "256", "--epochs", "1", "--perception", "truth", "--time-limit", "10", "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1200, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    record = json.loads((out / "train.json").read_text())
    history = record["history"]
    assert [h["iteration"] for h in history] == [1, 2, 3]
    assert history[-1]["env_steps"] >= 3 * 256 and history[-1]["episodes"] >= 2
    assert history[-1]["episode_return_mean"] is not None
    assert Path(record["checkpoint"]).is_dir()


def test_bad_arguments_are_one_line():
    proc = subprocess.run(
        [sys.executable, str(ROOT / "agents" / "train_rllib.py"), "--iterations", "0"], capture_output=True, text=True
    )
    assert proc.returncode == 2 and proc.stderr.startswith("error: ") and "fix:" in proc.stderr
