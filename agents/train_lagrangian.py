"""Constrained RL on tlsim/TrafficLight-v0: PPO (stable-baselines3) with a Lagrange multiplier on the cost.

The env's ``info["cost"]`` (1 per red-light violation; amber, collisions and hard brakes weighted
by ``config["cost"]``) is kept apart from the reward. PPO-Lagrangian maximises
``reward - lambda * cost`` while ``lambda`` follows dual ascent on the constraint
``E[episode cost] <= budget``: after each rollout, ``lambda += lambda_lr * (mean episode cost - budget)``,
floored at 0. That is the method OmniSafe calls PPOLag; OmniSafe's own Gymnasium wrapper takes
this env as it is, since the cost is in ``info["cost"]``.

    python agents/train_lagrangian.py --timesteps 50000 --budget 0.05 --out runs/lagrangian

Writes ``--out``/lagrangian.json: the command, and per rollout the multiplier and the mean
episode cost and reward of the episodes that finished in it.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script from anywhere

import tlsim  # noqa: E402,F401  (registers tlsim/TrafficLight-v0)


class LagrangianReward(gym.Wrapper):
    """Reward minus ``lam`` times the step's cost; keeps each finished episode's cost and reward."""

    def __init__(self, env: gym.Env, lam: float = 0.0) -> None:
        super().__init__(env)
        self.lam = lam
        self.finished: list[tuple[float, float]] = []
        self._cost = self._reward = 0.0

    def reset(self, **kwargs):
        self._cost = self._reward = 0.0
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._cost += info["cost"]
        self._reward += reward
        if terminated or truncated:
            self.finished.append((self._cost, self._reward))
        return obs, reward - self.lam * info["cost"], terminated, truncated, info

    def take_finished(self) -> list[tuple[float, float]]:
        out, self.finished = self.finished, []
        return out


def dual_update(lam: float, episode_cost: float, budget: float, lr: float) -> float:
    """One dual-ascent step: the multiplier grows while the mean episode cost exceeds the budget."""
    return max(0.0, lam + lr * (episode_cost - budget))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--timesteps", type=int, default=50_000)
    p.add_argument("--budget", type=float, default=0.05, help="allowed mean cost per episode")
    p.add_argument("--lambda-lr", type=float, default=0.5, help="dual ascent step on the multiplier")
    p.add_argument("--perception", default="noisy")
    p.add_argument("--time-limit", type=float, default=30.0, help="episode length after the ego departs [s]")
    p.add_argument("--n-steps", type=int, default=512, help="PPO rollout length per update")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/lagrangian")
    args = p.parse_args(argv)
    if args.timesteps < 1 or args.budget < 0 or args.n_steps < 2:
        print("error: --timesteps >= 1, --budget >= 0 and --n-steps >= 2 -- fix: pass valid numbers", file=sys.stderr)
        return 2

    # lazy: stable-baselines3 (the dev extra) only for training
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    config = {"perception": args.perception, "time_limit_s": args.time_limit, "ego": "random"}
    env = LagrangianReward(gym.make("tlsim/TrafficLight-v0", config=config))
    history: list[dict] = []

    class DualAscent(BaseCallback):
        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            done = env.take_finished()
            if not done:
                return
            cost = float(np.mean([c for c, _ in done]))
            env.lam = dual_update(env.lam, cost, args.budget, args.lambda_lr)
            history.append(
                {
                    "timesteps": int(self.num_timesteps),
                    "episodes": len(done),
                    "episode_cost_mean": cost,
                    "episode_reward_mean": float(np.mean([r for _, r in done])),
                    "lambda": env.lam,
                }
            )
            print(json.dumps(history[-1]), flush=True)

    batch = min(64, args.n_steps)
    model = PPO(
        "MultiInputPolicy", env, n_steps=args.n_steps, batch_size=batch, seed=args.seed, verbose=0, device="cpu"
    )
    try:
        model.learn(total_timesteps=args.timesteps, callback=DualAscent())
    finally:
        env.close()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    record = {"command": "python agents/train_lagrangian.py " + " ".join(sys.argv[1:] if argv is None else argv)}
    record["history"] = history
    tmp = out / "lagrangian.json.tmp"
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(out / "lagrangian.json")
    model.save(out / "policy_sb3.zip")
    return 0


if __name__ == "__main__":
    sys.exit(main())
