"""Train a PPO stop-line policy on tlsim/TrafficLight-v0 and compare it with the reference agents.

CleanRL style: one script, top to bottom. ``state`` observations, ``noisy`` perception,
cross4. Half the workers drive the scene's ego (it always meets red: the NS protected-left phase),
half a random signalized approach departing at a seeded time in [0, 100] s at 0.3x traffic
(every phase, with and without a queue). Reward shaping is done through the env's reward weights
only (``TRAIN_REWARD``). With ``--bc-episodes`` the policy first clones ``stop_line`` by DAgger
(``tlsim.envs.imitation``: actor to its actions, critic to the returns), saved as the step-0
checkpoint, and PPO fine-tunes from there (PPO from scratch never found the stop 0-5 m before
the line on cross4). At the end the exported policy (``--out``/policy.pt, driven by
``agents/ppo.py``, the same agent ``python -m tlsim.run --agent ppo`` loads) and the
``ignore_lights`` and ``stop_line`` agents are scored on the same seeded episodes; the figures go
to ``--out``/eval.json and eval.md.

    python agents/train_ppo.py --bc-episodes 32 --timesteps 400000 --lr 1e-4 --log-std-init -1.6 \
        --seed 0 --n-envs 2 --out /tmp/ppo --runs runs/ppo_bc     # models/ppo_stop/card.md has the exact commands

Needs stable-baselines3 (the dev extra). Checkpoints (SB3 zips, written atomically) go to
``--runs``/checkpoints every ``--checkpoint-every`` steps. ``--eval-only`` skips training and
scores the policy already in ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # run as a script from anywhere

import gymnasium as gym  # noqa: E402

import tlsim  # noqa: E402,F401  (registers tlsim/TrafficLight-v0)
from tlsim.envs.imitation import Demonstrations, actor_fn, collect, fit_policy  # noqa: E402
from tlsim.envs.policy import MlpPolicy, PolicyFeatures, UnitAction, export_policy  # noqa: E402
from tlsim.fsutil import atomic_write_text  # noqa: E402
from tlsim.planning import load_agent  # noqa: E402

# Env weights for training: a red run must cost more than the progress it buys within PPO's
# horizon (gamma 0.995 ~ 13 s), a correct stop must pay for the waiting, and speeding must cost
# more than the progress it adds (without that term the policy drives at 25 m/s and cannot stop).
# The progress weight is high enough that waiting 50 m short of the line costs more than the
# braking needed to reach it.
TRAIN_REWARD = {
    "progress": 0.1,
    "comfort": 0.02,
    "red_violation": 30.0,
    "amber_violation": 5.0,
    "collision": 30.0,
    "false_stop": 2.0,
    "hard_brake": 0.2,
    "stopped_correctly": 5.0,
    "speeding": 0.03,
}
SCENE_EGO = {"ego": "scene"}
RANDOM_EGO = {"ego": "random", "ego_depart_s": [0.0, 100.0], "traffic_density": 0.3}
BASE = {"scene": "cross4", "perception": "noisy", "observation": {"type": "state"}}
COUNTS = ("red_violations", "amber_violations", "stopped_correctly", "false_stops", "collisions", "hard_brakes")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--timesteps", type=int, default=200_000, help="PPO environment steps (1/15 s each)")
    p.add_argument("--seed", type=int, default=0, help="seeds PPO, torch, numpy and the training episodes")
    p.add_argument("--out", default="models/ppo_stop", help="folder for policy.pt, policy.json, eval.json, eval.md")
    p.add_argument("--runs", default="runs/ppo_stop", help="folder for SB3 checkpoints and the training log")
    p.add_argument("--n-envs", type=int, default=2, help="env worker processes (one SUMO per process)")
    p.add_argument(
        "--eval-episodes",
        type=int,
        default=16,
        help="seeded evaluation episodes per agent (half scene ego, half random)",
    )
    p.add_argument("--eval-seed", type=int, default=10_000, help="first evaluation seed")
    p.add_argument("--eval-time-limit", type=float, default=60.0, help="evaluation episode length [s]")
    p.add_argument("--train-time-limit", type=float, default=60.0, help="training episode length [s]")
    p.add_argument("--n-steps", type=int, default=512, help="PPO rollout steps per env worker between updates")
    p.add_argument("--checkpoint-every", type=int, default=25_000, help="steps between checkpoints")
    p.add_argument(
        "--max-minutes", type=float, default=None, help="stop training after this wall time (then export and evaluate)"
    )
    p.add_argument("--eval-only", action="store_true", help="skip training; evaluate the policy in --out")
    p.add_argument(
        "--select-from",
        nargs="*",
        default=None,
        metavar="DIR",
        help="skip training; pick the best SB3 checkpoint (*.zip) in these folders on validation episodes "
        "(seeds from --select-seed, never the evaluation seeds), export it to --out, then evaluate",
    )
    p.add_argument("--select-seed", type=int, default=20_000, help="first validation seed for --select-from")
    p.add_argument("--select-episodes", type=int, default=16, help="validation episodes per checkpoint")
    p.add_argument(
        "--continue-from",
        default=None,
        help="an SB3 checkpoint zip (e.g. runs/ppo_stop/final.zip) to keep training "
        "for --timesteps more steps (its step count and optimiser state carry on)",
    )
    p.add_argument(
        "--bc-episodes",
        type=int,
        default=0,
        help="warm start: behaviour-clone --bc-expert on this many "
        "episodes per DAgger round before PPO (0 = PPO from scratch)",
    )
    p.add_argument(
        "--bc-rounds", type=int, default=3, help="DAgger rounds (round 0: the expert drives; later: the clone)"
    )
    p.add_argument("--bc-epochs", type=int, default=30, help="supervised epochs over the demonstrations, per round")
    p.add_argument("--bc-expert", default="stop_line", help="the planner to clone (a name or agents/*.py path)")
    p.add_argument("--bc-seed", type=int, default=30_000, help="first seed of the demonstration episodes")
    p.add_argument("--lr", type=float, default=3e-4, help="PPO learning rate")
    p.add_argument("--log-std-init", type=float, default=-1.0, help="initial log std of PPO's Gaussian (unit action)")
    return p.parse_args(argv)


def train_config(rank: int, time_limit_s: float) -> dict:
    return {
        **BASE,
        **(SCENE_EGO if rank % 2 == 0 else RANDOM_EGO),
        "reward": TRAIN_REWARD,
        "terminate_on_red": True,
        "time_limit_s": time_limit_s,
    }


def make_bc_env(time_limit_s: float):
    """``rank -> env`` for the demonstrations: the training configs, in PPO's observation and action spaces."""

    def make(rank: int):
        return UnitAction(PolicyFeatures(gym.make("tlsim/TrafficLight-v0", config=train_config(rank, time_limit_s))))

    return make


def behaviour_clone(policy, args, gamma: float) -> dict:
    """DAgger warm start of an SB3 ``ActorCriticPolicy``'s actor (and critic) from ``args.bc_expert``, in
    place; a summary per round."""
    expert = load_agent(args.bc_expert)
    demos, rounds = Demonstrations(), []
    for r in range(args.bc_rounds):
        t0 = time.perf_counter()
        episodes = [(i % 2, args.bc_seed + 1000 * r + i) for i in range(args.bc_episodes)]
        new = collect(
            make_bc_env(args.train_time_limit),
            expert,
            episodes,
            gamma,
            learner=None if r == 0 else actor_fn(policy),
            round_index=r,
        )
        demos = demos.extend(new)
        fit = fit_policy(
            policy, demos, epochs=args.bc_epochs, seed=args.seed + r, value_from_round=min(1, args.bc_rounds - 1)
        )
        ep = new.episodes
        row = {
            "round": r,
            "driver": args.bc_expert if r == 0 else "clone",
            "episodes": len(ep),
            "samples": int(len(new.actions)),
            "total_samples": int(len(demos.actions)),
            "red_violations": int(sum(e["red_violations"] or 0 for e in ep)),
            "collisions": int(sum(e["collisions"] or 0 for e in ep)),
            "stopped_correctly": int(sum(e["stopped_correctly"] or 0 for e in ep)),
            "mean_score": float(np.mean([e["score"] for e in ep if e["score"] is not None])),
            "mean_return": float(np.mean([e["return"] for e in ep])),
            "fit": fit,
            "wall_s": round(time.perf_counter() - t0, 1),
        }
        rounds.append(row)
        print(
            f"bc round {r} ({row['driver']} drove): reds {row['red_violations']}, collisions {row['collisions']}, "
            f"correct stops {row['stopped_correctly']}, score {row['mean_score']:.3f}; actor mse "
            f"{fit['first']['actor_mse']:.4f} -> {fit['last']['actor_mse']:.4f} on {fit['samples']} samples",
            flush=True,
        )
    return {
        "expert": args.bc_expert,
        "episodes_per_round": args.bc_episodes,
        "rounds": rounds,
        "seeds": [args.bc_seed, args.bc_seed + 1000 * (args.bc_rounds - 1) + args.bc_episodes - 1],
    }


def save_model(model, path: Path) -> None:
    """Save an SB3 model to ``path`` (a .zip) atomically: written beside it, then renamed."""
    tmp = path.with_name(f".{path.stem}.tmp.{os.getpid()}.zip")  # SB3 appends .zip to other names
    model.save(tmp)
    os.replace(tmp, path)


def make_train_env(rank: int, seed: int, time_limit_s: float):
    def thunk():
        from stable_baselines3.common.monitor import (
            Monitor,  # lazy: stable-baselines3 (dev extra) imports torch; only a training env needs it
        )

        env = Monitor(
            UnitAction(PolicyFeatures(gym.make("tlsim/TrafficLight-v0", config=train_config(rank, time_limit_s))))
        )
        env.reset(seed=seed + 1000 * rank)  # later resets draw episode seeds from this stream
        return env

    return thunk


def eval_episodes(n: int, first_seed: int, time_limit_s: float) -> list[tuple[str, int, dict]]:
    """The fixed evaluation set: alternating scene-ego and random-ego episodes, default rewards, no early end on red."""
    out = []
    for i in range(n):
        kind, ego = ("scene", SCENE_EGO) if i % 2 == 0 else ("random", RANDOM_EGO)
        out.append((kind, first_seed + i, {**BASE, **ego, "time_limit_s": time_limit_s}))
    return out


def evaluate(agent, episodes) -> list[dict]:
    """Drive ``agent`` (a tlsim.planning agent) through the env on each episode; the judge's figures per episode."""
    rows = []
    for kind, seed, config in episodes:
        env = gym.make("tlsim/TrafficLight-v0", config=config)
        env.reset(seed=seed)
        agent.reset()
        ret, done = 0.0, False
        while not done:
            accel = agent.act(env.unwrapped.last_observation)
            _, reward, term, trunc, info = env.step(np.array([accel], np.float32))
            ret, done = ret + reward, term or trunc
        env.close()
        j = info["judge"]
        rows.append(
            {
                "kind": kind,
                "seed": seed,
                "score": j["score"],
                "route_completion": j["route_completion"],
                "return": ret,
                **{k: j[k] for k in COUNTS},
            }
        )
    return rows


def summarize(rows: list[dict]) -> dict:
    return {
        "episodes": len(rows),
        **{k: int(sum(r[k] for r in rows)) for k in COUNTS},
        "mean_score": float(np.mean([r["score"] for r in rows])),
        "mean_route_completion": float(np.mean([r["route_completion"] for r in rows])),
        "mean_return": float(np.mean([r["return"] for r in rows])),
    }


def table(summaries: dict) -> str:
    head = (
        "agent",
        "red violations",
        "amber violations",
        "correct stops",
        "false stops",
        "collisions",
        "hard brakes",
        "mean score",
        "route completion",
    )
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for name, s in summaries.items():
        lines.append(
            f"| {name} | {s['red_violations']} | {s['amber_violations']} | {s['stopped_correctly']} | {s['false_stops']} "
            f"| {s['collisions']} | {s['hard_brakes']} | {s['mean_score']:.3f} | {s['mean_route_completion']:.3f} |"
        )
    return "\n".join(lines)


# The guard matters: spawned env workers import this file as __mp_main__ and must not train.
args = parse_args() if __name__ == "__main__" else None
if args is not None:
    import torch

    # 1. Seeding: one seed drives PPO, torch, numpy and the training episodes.
    random.seed(args.seed)
    np.random.seed(args.seed)
    torch.manual_seed(args.seed)
    torch.set_num_threads(1)  # a 64x64 MLP gains nothing from threads; the env workers need the cores
    out, runs = Path(args.out), Path(args.runs)
    out.mkdir(parents=True, exist_ok=True)
    (runs / "checkpoints").mkdir(parents=True, exist_ok=True)
    train_info = {}

    if args.select_from:
        # 1b. Model selection: every checkpoint on validation episodes, safest first (red + amber
        # violations + collisions), then the best mean score.
        import glob
        import tempfile

        from stable_baselines3 import PPO

        ckpts = sorted({p for d in args.select_from for p in glob.glob(str(Path(d) / "*.zip"))})
        if not ckpts:
            sys.exit(f"error: no checkpoint zips in {args.select_from}")
        val = eval_episodes(args.select_episodes, args.select_seed, args.eval_time_limit)
        table_rows, best = [], None
        for ck in ckpts:
            with tempfile.TemporaryDirectory() as tmp:
                m = PPO.load(ck, device="cpu")
                export_policy(m, Path(tmp), {"checkpoint": ck})
                s_ = summarize(evaluate(load_agent(str(ROOT / "agents" / "ppo.py"), policy=tmp), val))
            unsafe = s_["red_violations"] + s_["amber_violations"] + s_["collisions"]
            row = {"checkpoint": ck, "timesteps": int(m.num_timesteps), "unsafe": unsafe, **s_}
            table_rows.append(row)
            print(f"select {Path(ck).name}: unsafe {unsafe}, score {s_['mean_score']:.3f}", flush=True)
            if best is None or (unsafe, -s_["mean_score"]) < (best["unsafe"], -best["mean_score"]):
                best = row
        m = PPO.load(best["checkpoint"], device="cpu")
        train_info = {
            "selected_checkpoint": best["checkpoint"],
            "timesteps": best["timesteps"],
            "selection": {
                "seeds": [args.select_seed, args.select_seed + args.select_episodes - 1],
                "rule": "fewest red + amber violations + collisions, then best mean score",
                "table": table_rows,
            },
        }
        export_policy(m, out, {"train_command": " ".join(["python", *sys.argv]), "seed": args.seed, **train_info})
        print(f"selected {best['checkpoint']} ({best['timesteps']} steps)", flush=True)

    if not args.eval_only and not args.select_from:
        from stable_baselines3 import PPO
        from stable_baselines3.common.callbacks import BaseCallback
        from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

        # 2a. Warm start (optional): DAgger on a free-standing policy of PPO's architecture, before
        # any training env exists (libsumo allows one simulation per process, and with one
        # worker the training env lives in this process).
        policy_kwargs = {"net_arch": {"pi": [64, 64], "vf": [64, 64]}, "log_std_init": args.log_std_init}
        bc_policy, bc_info = None, None
        if args.bc_episodes and not args.continue_from:
            from stable_baselines3.common.policies import ActorCriticPolicy

            probe_env = make_bc_env(args.train_time_limit)(0)
            spaces = probe_env.observation_space, probe_env.action_space
            probe_env.close()
            bc_policy = ActorCriticPolicy(*spaces, lambda _: args.lr, **policy_kwargs)
            bc_info = behaviour_clone(bc_policy, args, gamma=0.995)
            atomic_write_text(runs / "bc.json", json.dumps(bc_info, indent=1))

        # 2b. Environments: one SUMO per process, so workers are processes.
        thunks = [make_train_env(r, args.seed, args.train_time_limit) for r in range(args.n_envs)]
        venv = SubprocVecEnv(thunks, start_method="spawn") if args.n_envs > 1 else DummyVecEnv(thunks)
        venv.seed(args.seed)

        # 3. PPO: small MLP, unit action range (UnitAction maps it to [-6, 3] m/s^2).
        if args.continue_from:
            model = PPO.load(args.continue_from, env=venv, device="cpu")
            if model.n_steps != args.n_steps:
                sys.exit(f"error: {args.continue_from} used --n-steps {model.n_steps}; pass the same to continue it")
        else:
            model = PPO(
                "MlpPolicy",
                venv,
                n_steps=args.n_steps,
                batch_size=min(128, args.n_steps * args.n_envs),
                n_epochs=10,
                learning_rate=args.lr,
                gamma=0.995,
                gae_lambda=0.95,
                clip_range=0.2,
                ent_coef=0.0,
                policy_kwargs=policy_kwargs,
                seed=args.seed,
                device="cpu",
                verbose=0,
            )
        if bc_policy is not None:
            # 3b. The warm start goes in, and is saved as the step-0 checkpoint, so selection can
            # tell what PPO's fine-tuning added (or took away).
            model.policy.load_state_dict(bc_policy.state_dict())
            save_model(model, runs / "checkpoints" / "ppo_0.zip")

        class Checkpoints(BaseCallback):
            """Atomic SB3 checkpoints every ``every`` steps, a progress line in the log, and the wall-time cap."""

            def __init__(self, every: int, max_s: float | None) -> None:
                super().__init__()
                self.every, self.next, self.t0, self.max_s = every, every, time.perf_counter(), max_s

            def _on_training_start(self) -> None:
                self.next = self.num_timesteps + self.every  # a continued run starts past zero

            def _on_step(self) -> bool:
                if self.max_s is not None and time.perf_counter() - self.t0 > self.max_s:
                    print(f"wall-time cap reached at {self.num_timesteps} steps", flush=True)
                    return False
                if self.num_timesteps >= self.next:
                    self.next += self.every
                    save_model(self.model, runs / "checkpoints" / f"ppo_{self.num_timesteps}.zip")
                    ep = [e["r"] for e in self.model.ep_info_buffer]
                    print(
                        f"{self.num_timesteps} steps  {time.perf_counter() - self.t0:.0f} s  "
                        f"ep return {np.mean(ep) if ep else float('nan'):.2f} over {len(ep)}",
                        flush=True,
                    )
                return True

        # 4. Train.
        t0 = time.perf_counter()
        start = int(model.num_timesteps)
        model.learn(
            total_timesteps=args.timesteps,
            reset_num_timesteps=not args.continue_from,
            callback=Checkpoints(args.checkpoint_every, None if args.max_minutes is None else 60.0 * args.max_minutes),
        )
        train_s = time.perf_counter() - t0
        venv.close()
        save_model(model, runs / "final.zip")
        train_info = {
            "timesteps": int(model.num_timesteps),
            "continued_from": args.continue_from,
            "continued_at": start if args.continue_from else None,
            "train_wall_s": round(train_s, 1),
            "steps_per_s": round((model.num_timesteps - start) / train_s, 1),
            "lr": args.lr,
            "log_std_init": args.log_std_init,
            "behaviour_cloning": bc_info,
        }
        print(f"trained {model.num_timesteps} steps in {train_s:.0f} s", flush=True)

        # 5. Export the deterministic actor (plain state_dict) and check it against SB3's predict.
        export_policy(model, out, {"train_command": " ".join(["python", *sys.argv]), "seed": args.seed, **train_info})
        probe = np.random.default_rng(0).uniform(-1, 3, (64, 17)).astype(np.float32)
        mine = np.array([np.clip(MlpPolicy(out)(x), -1, 1) for x in probe])
        theirs = model.predict(probe, deterministic=True)[0][:, 0]
        assert np.allclose(mine, theirs, atol=1e-5), "exported policy differs from SB3's"

    # 6. Evaluate the exported policy, through the agent tlsim.run loads, against the references.
    episodes = eval_episodes(args.eval_episodes, args.eval_seed, args.eval_time_limit)
    results, t0 = {}, time.perf_counter()
    for name, agent in (
        ("ppo", load_agent(str(ROOT / "agents" / "ppo.py"), policy=str(out))),
        ("ignore_lights", load_agent("ignore_lights")),
        ("stop_line", load_agent("stop_line")),
    ):
        results[name] = evaluate(agent, episodes)
        print(name, summarize(results[name]), flush=True)
    eval_s = time.perf_counter() - t0
    summaries = {k: summarize(v) for k, v in results.items()}

    # 7. Report: JSON with every episode, markdown with the table.
    report = {
        "episodes": [{"kind": k, "seed": s} for k, s, _ in episodes],
        "eval_time_limit_s": args.eval_time_limit,
        "scene_ego": SCENE_EGO,
        "random_ego": RANDOM_EGO,
        "base": BASE,
        "train_reward": TRAIN_REWARD,
        "summary": summaries,
        "per_episode": results,
        "train": train_info,
        "eval_wall_s": round(eval_s, 1),
        "machine": f"{platform.machine()} {os.cpu_count()} cores, Python {platform.python_version()}",
    }
    atomic_write_text(out / "eval.json", json.dumps(report, indent=1))
    md = (
        f"Evaluation: {len(episodes)} seeded cross4 episodes (seeds {args.eval_seed}-{args.eval_seed + len(episodes) - 1}; "
        f"even: the scene's ego, which meets red; odd: a random approach departing in [0, 100] s at 0.3x traffic), "
        f"{args.eval_time_limit:.0f} s each, noisy perception, the same seeds for every agent. "
        "Counts are totals; score and route completion are means.\n\n" + table(summaries) + "\n"
    )
    atomic_write_text(out / "eval.md", md)
    print(md)
