"""Behaviour cloning with DAgger: a warm start for PPO from a reference planner.

PPO from a random policy has to discover stopping 0-5 m before a red line by chance, and on
cross4 it never did (``models/ppo_stop``'s first two runs). Here the actor starts as a copy of
a planner (``stop_line`` by default) and the critic as an estimate of that policy's returns;
PPO then fine-tunes both on the env's reward. The rounds follow DAgger (Ross et al., 2011):
round 0 lets the expert drive, later rounds let the current clone drive while the expert
labels every visited state, so the clone learns to recover from its own mistakes.

Everything here works in the spaces PPO sees: :func:`tlsim.envs.policy.features` for
observations and the unit action of :func:`tlsim.envs.policy.to_acceleration`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from tlsim.envs.policy import ACCEL_HIGH, ACCEL_LOW


def unit_action(accel_mps2: float) -> float:
    """The unit action in [-1, 1] that :func:`~tlsim.envs.policy.to_acceleration` maps to ``accel_mps2``
    (clipped to the env's [-6, 3] m/s^2 first)."""
    a = float(np.clip(accel_mps2, ACCEL_LOW, ACCEL_HIGH))
    return a / -ACCEL_LOW if a < 0 else a / ACCEL_HIGH


@dataclass
class Demonstrations:
    """Visited states with the expert's label, and the discounted return that followed each.

    Attributes:
        obs: float32 (N, F) policy features.
        actions: float32 (N,) the expert's unit action in each state.
        returns: float32 (N,) discounted return [reward units] from each state on, under the
            policy that drove (truncation at the time limit is not bootstrapped).
        driver: (N,) round index that drove each sample (0 = the expert).
        episodes: per-episode summaries (round, seed, return, steps, the judge's counts).
    """

    obs: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), np.float32))
    actions: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    returns: np.ndarray = field(default_factory=lambda: np.zeros(0, np.float32))
    driver: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    episodes: list = field(default_factory=list)

    def extend(self, other: "Demonstrations") -> "Demonstrations":
        if not len(self.actions):
            return other
        return Demonstrations(
            np.concatenate([self.obs, other.obs]),
            np.concatenate([self.actions, other.actions]),
            np.concatenate([self.returns, other.returns]),
            np.concatenate([self.driver, other.driver]),
            self.episodes + other.episodes,
        )


def discounted(rewards: np.ndarray, gamma: float) -> np.ndarray:
    """Reward-to-go: ``G_t = r_t + gamma G_{t+1}``, G after the last step 0."""
    out = np.zeros(len(rewards), np.float64)
    g = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        g = float(rewards[t]) + gamma * g
        out[t] = g
    return out.astype(np.float32)


def collect(
    make_env: Callable[[int], "object"],
    expert,
    episodes: list[tuple[int, int]],
    gamma: float,
    learner: Optional[Callable[[np.ndarray], float]] = None,
    round_index: int = 0,
) -> Demonstrations:
    """Drive ``episodes`` and record expert labels.

    Args:
        make_env: ``rank -> env``, an env wrapped by ``PolicyFeatures`` and ``UnitAction``.
        expert: a :mod:`tlsim.planning` agent; it labels each state from ``env.unwrapped.last_observation``.
        episodes: ``(rank, seed)`` per episode.
        gamma: discount of the returns.
        learner: features -> unit action; when given it drives (DAgger), else the expert drives.
        round_index: recorded in :attr:`Demonstrations.driver` and the episode summaries.
    """
    obs_l, act_l, ret_l, epis = [], [], [], []
    env, env_rank = None, None
    try:
        for rank, seed in episodes:
            if rank != env_rank:  # libsumo runs one simulation per process: one env open at a time
                if env is not None:
                    env.close()
                env, env_rank = make_env(rank), rank
            obs, _ = env.reset(seed=seed)
            expert.reset()
            rewards, done, info = [], False, {}
            while not done:
                label = unit_action(expert.act(env.unwrapped.last_observation))
                drive = label if learner is None else float(np.clip(learner(obs), -1.0, 1.0))
                obs_l.append(np.asarray(obs, np.float32))
                act_l.append(label)
                obs, reward, term, trunc, info = env.step(np.array([drive], np.float32))
                rewards.append(reward)
                done = term or trunc
            ret_l.append(discounted(np.asarray(rewards), gamma))
            judge = info.get("judge", {})
            epis.append(
                {
                    "round": round_index,
                    "rank": rank,
                    "seed": seed,
                    "steps": len(rewards),
                    "return": float(np.sum(rewards)),
                    **{
                        k: judge.get(k)
                        for k in (
                            "red_violations",
                            "amber_violations",
                            "stopped_correctly",
                            "false_stops",
                            "collisions",
                            "score",
                        )
                    },
                }
            )
    finally:
        if env is not None:
            env.close()
    n = len(act_l)
    return Demonstrations(
        np.stack(obs_l).astype(np.float32) if n else np.zeros((0, 0), np.float32),
        np.asarray(act_l, np.float32),
        np.concatenate(ret_l) if ret_l else np.zeros(0, np.float32),
        np.full(n, round_index, np.int64),
        epis,
    )


def fit_policy(
    policy,
    demos: Demonstrations,
    epochs: int = 30,
    batch: int = 256,
    lr: float = 1e-3,
    seed: int = 0,
    value_from_round: Optional[int] = None,
) -> dict:
    """Fit an SB3 ``ActorCriticPolicy`` in place: the actor's mean to the expert's unit actions (MSE),
    and the critic to the recorded returns (MSE, on the samples driven in rounds >= ``value_from_round``;
    None skips the critic). Returns the first and last epoch's losses."""
    import torch  # lazy: torch takes seconds to import; collecting demonstrations does not need it

    gen = torch.Generator().manual_seed(seed)
    x = torch.as_tensor(demos.obs)
    y = torch.as_tensor(demos.actions).reshape(-1, 1)
    g = torch.as_tensor(demos.returns).reshape(-1, 1)
    use_v = (
        torch.zeros(len(y), dtype=torch.bool)
        if value_from_round is None
        else torch.as_tensor(demos.driver >= value_from_round)
    )
    actor = [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]
    critic = [*policy.mlp_extractor.value_net.parameters(), *policy.value_net.parameters()]
    opt = torch.optim.Adam(actor + (critic if value_from_round is not None else []), lr=lr)
    history = []
    policy.set_training_mode(True)
    for _ in range(epochs):
        perm = torch.randperm(len(y), generator=gen)
        tot_a = tot_v = 0.0
        for i in range(0, len(y), batch):
            idx = perm[i : i + batch]
            feats = policy.extract_features(x[idx])
            pi_lat, vf_lat = policy.mlp_extractor(feats)
            loss_a = torch.nn.functional.mse_loss(policy.action_net(pi_lat), y[idx])
            loss = loss_a
            mask = use_v[idx]
            loss_v = torch.zeros(())
            if mask.any():
                loss_v = torch.nn.functional.mse_loss(policy.value_net(vf_lat)[mask], g[idx][mask])
                loss = loss + 0.01 * loss_v  # returns are O(10): keep the actor's gradient in charge
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            tot_a += loss_a.item() * len(idx)
            tot_v += loss_v.item() * len(idx)
        history.append({"actor_mse": tot_a / len(y), "value_mse": tot_v / len(y)})
    policy.set_training_mode(False)
    return {"first": history[0], "last": history[-1], "epochs": epochs, "samples": int(len(y))}


def actor_fn(policy) -> Callable[[np.ndarray], float]:
    """The deterministic actor of an SB3 policy as ``features -> unit action``."""
    import torch  # lazy: as in fit_policy

    def act(obs: np.ndarray) -> float:
        with torch.no_grad():
            t = torch.as_tensor(np.asarray(obs, np.float32)).reshape(1, -1)
            return float(policy.action_net(policy.mlp_extractor.forward_actor(policy.extract_features(t)))[0, 0])

    return act
