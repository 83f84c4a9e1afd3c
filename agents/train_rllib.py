"""Train PPO on tlsim/TrafficLight-v0 with Ray RLlib, on a local Ray or on a cluster.

The env is registered with ``ray.tune.register_env`` and built inside each env runner (a Ray
actor: its own process, so each holds libsumo), its ``Dict`` observation flattened by
gymnasium's ``FlattenObservation``. Each iteration prints the episode figures RLlib reports; at
the end they go to ``--out``/train.json with the command, and the checkpoint to ``--out``/checkpoint.

    python agents/train_rllib.py --iterations 20 --env-runners 2 --out runs/rllib      # local Ray
    python agents/train_rllib.py --address ray://head:10001 --env-runners 16 ...        # a cluster

A cluster's workers must have tlsim installed (the same checkout). ``--perception`` and
``--time-limit`` set the env's config (default ``noisy``, 30 s); ``models/ppo_rllib/card.md``
records a short run's figures.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script from anywhere

ENV_NAME = "tlsim-traffic-light"


def make_env(env_config: dict):
    """The env RLlib's runners build: TrafficLight-v0 with flat observations."""
    # lazy: this runs inside each Ray env runner process, which imports what it needs itself
    import gymnasium as gym

    from tlsim.envs.traffic_light import TrafficLightEnv

    return gym.wrappers.FlattenObservation(TrafficLightEnv(config=dict(env_config)))


def build_config(args: argparse.Namespace):
    """The PPO algorithm config for ``args`` (RLlib's new API stack)."""
    # lazy: Ray and RLlib take seconds to import; --help should not wait for them
    from ray.rllib.algorithms.ppo import PPOConfig

    env_config = {"perception": args.perception, "time_limit_s": args.time_limit, "ego": "random"}
    return (
        PPOConfig()
        .environment(ENV_NAME, env_config=env_config)
        .env_runners(
            num_env_runners=args.env_runners,
            num_envs_per_env_runner=1,
            rollout_fragment_length="auto",
            num_cpus_per_env_runner=1,
        )
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=args.batch,
            minibatch_size=min(128, args.batch),
            num_epochs=args.epochs,
            lr=args.lr,
            gamma=0.99,
        )
        .debugging(seed=args.seed)
    )


def episode_figures(result: dict) -> dict:
    """The figures of one ``algo.train()`` result that a card reports."""
    runners = result.get("env_runners", {})
    return {
        "iteration": result.get("training_iteration"),
        "env_steps": result.get("num_env_steps_sampled_lifetime", runners.get("num_env_steps_sampled_lifetime")),
        "episodes": runners.get("num_episodes_lifetime"),
        "episode_return_mean": runners.get("episode_return_mean"),
        "episode_len_mean": runners.get("episode_len_mean"),
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--iterations", type=int, default=20)
    p.add_argument("--env-runners", type=int, default=2, help="RLlib env runners (Ray actors, one CPU each)")
    p.add_argument("--address", default=None, help="Ray cluster address (default: start a local Ray)")
    p.add_argument("--perception", default="noisy")
    p.add_argument("--time-limit", type=float, default=30.0, help="episode length after the ego departs [s]")
    p.add_argument("--batch", type=int, default=1024, help="env steps per training iteration")
    p.add_argument("--epochs", type=int, default=4)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/rllib")
    args = p.parse_args(argv)
    if args.iterations < 1 or args.env_runners < 0 or args.batch < 1:
        print(
            "error: --iterations and --batch must be >= 1, --env-runners >= 0 -- fix: pass positive numbers",
            file=sys.stderr,
        )
        return 2

    import ray  # lazy: see build_config
    from ray.tune.registry import register_env

    if args.address:
        ray.init(address=args.address, log_to_driver=False)
    else:
        ray.init(num_cpus=max(1, args.env_runners) + 1, include_dashboard=False, log_to_driver=False)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        register_env(ENV_NAME, make_env)
        algo = build_config(args).build_algo()
        history = []
        t0 = time.perf_counter()
        for _ in range(args.iterations):
            fig = episode_figures(algo.train())
            fig["wall_s"] = round(time.perf_counter() - t0, 1)
            history.append(fig)
            print(json.dumps(fig), flush=True)
        checkpoint = algo.save_to_path(str((out / "checkpoint").resolve()))
        algo.stop()
    finally:
        ray.shutdown()
    record = {
        "command": "python agents/train_rllib.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "history": history,
        "checkpoint": str(checkpoint),
    }
    tmp = out / "train.json.tmp"
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(out / "train.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
