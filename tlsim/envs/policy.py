"""A small MLP policy over TrafficLight-v0's ``state`` observations, and the agent that runs it.

One feature map and one action map are shared by training (``agents/train_ppo.py`` wraps the
env with :class:`PolicyFeatures` and :class:`UnitAction`) and by the agent (``agents/ppo.py``
builds the env's own observation dict with :func:`~tlsim.envs.traffic_light.state_observation`
and applies the same maps), so the policy sees identical numbers in the env and in ``tlsim.run``.

The policy file is a plain torch ``state_dict`` (``policy.pt``, loaded with
``weights_only=True``) beside ``policy.json`` (layer sizes, feature version, action bounds):
no pickle, and no stable-baselines3 needed to drive.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Optional

import gymnasium as gym
import numpy as np

from tlsim.envs.traffic_light import state_observation
from tlsim.errors import ConfigError
from tlsim.fsutil import atomic_write_bytes, atomic_write_text

#: Bump when :func:`features` changes: a policy trained on other features is refused.
FEATURES_VERSION = 1
#: The env's continuous action bounds [m/s^2].
ACCEL_LOW, ACCEL_HIGH = -6.0, 3.0
#: Stop margin the required-deceleration feature aims for [m] (the stop-line planner's).
STOP_MARGIN_M = 1.5
FEATURE_NAMES = (
    "speed",
    "acceleration",
    "has_stop",
    "stop_distance",
    "required_decel",
    "red",
    "yellow",
    "red_yellow",
    "green",
    "off",
    "unknown",
    "signal_confidence",
    "signal_age",
    "has_leader",
    "leader_gap",
    "leader_speed",
    "speed_limit",
)


def features(state: dict) -> np.ndarray:
    """The policy input (float32, ``len(FEATURE_NAMES)``) from the env's ``state`` observation dict.

    Scaled to roughly [-1, 3]: speeds / 15 m/s, distances / 50 m (clipped at 150 m, and a flag for
    "none"), acceleration / 3 m/s^2, age / 10 s. ``time`` is left out on purpose: a policy that
    reads the clock learns the training episodes' timing, not the signal.
    ``required_decel`` is ``v^2 / (2 (d - margin))`` / 6 m/s^2 (clipped to [0, 2]): the
    deceleration that stops the bumper at the margin, which an MLP finds hard to compute itself.
    """
    v = float(state["speed"][0])
    d = float(state["stop_distance"][0])
    has_stop = d < 999.0
    room = d - STOP_MARGIN_M
    need = min(v * v / (2.0 * max(room, 0.25)), 12.0) if has_stop and d > -0.5 else 0.0
    gap = float(state["leader_gap"][0])
    has_leader = gap < 999.0
    out = [
        v / 15.0,
        float(state["acceleration"][0]) / 3.0,
        float(has_stop),
        np.clip(d, -10.0, 150.0) / 50.0 if has_stop else 3.0,
        need / 6.0,
        *(float(x) for x in state["signal"]),
        float(state["signal_confidence"][0]),
        min(float(state["signal_age"][0]), 10.0) / 10.0,
        float(has_leader),
        min(gap, 150.0) / 50.0 if has_leader else 3.0,
        float(state["leader_speed"][0]) / 15.0,
        float(state["speed_limit"][0]) / 15.0,
    ]
    return np.asarray(out, np.float32)


def to_acceleration(unit_action) -> float:
    """The policy's action in [-1, 1] (clipped) as an acceleration [m/s^2] in [-6, 3].

    Piecewise linear with 0 -> 0 m/s^2 (-1 -> -6, +1 -> +3): a fresh policy, whose mean action is
    about 0, holds its speed instead of braking at the range's midpoint (-1.5 m/s^2).
    """
    u = float(np.clip(np.asarray(unit_action, np.float64).reshape(-1)[0], -1.0, 1.0))
    return -u * ACCEL_LOW if u < 0 else u * ACCEL_HIGH


class PolicyFeatures(gym.ObservationWrapper):
    """Observations become :func:`features` (a ``Box``); the env must be in ``state`` mode."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = gym.spaces.Box(-10.0, 10.0, (len(FEATURE_NAMES),), np.float32)

    def observation(self, observation: dict) -> np.ndarray:
        return features(observation)


class UnitAction(gym.ActionWrapper):
    """Actions in ``Box([-1], [1])`` mapped by :func:`to_acceleration` (PPO's Gaussian suits a unit range)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def action(self, action) -> np.ndarray:
        return np.array([to_acceleration(action)], np.float32)


def _build(hidden: list, activation: str):
    """The actor network: Linear/activation layers, then a linear head to the action mean."""
    import torch  # lazy: torch takes seconds to import; only a process that trains or drives a policy needs it

    act = {"Tanh": torch.nn.Tanh, "ReLU": torch.nn.ReLU}[activation]
    sizes = [len(FEATURE_NAMES), *hidden, 1]
    layers: list = []
    for i in range(len(sizes) - 1):
        layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
        if i < len(sizes) - 2:
            layers.append(act())
    return torch.nn.Sequential(*layers).requires_grad_(False)


def export_policy(model, out_dir: Path, extra: Optional[dict] = None) -> Path:
    """Write the deterministic actor of an SB3 PPO ``MlpPolicy`` as ``policy.pt`` (state_dict) and
    ``policy.json`` (atomic writes)."""
    import torch  # lazy: torch takes seconds to import; only a process that trains or drives a policy needs it

    src = [*model.policy.mlp_extractor.policy_net, model.policy.action_net]
    hidden = [m.out_features for m in src if isinstance(m, torch.nn.Linear)][:-1]
    activation = type(next(m for m in src if not isinstance(m, torch.nn.Linear))).__name__
    net = _build(hidden, activation)
    for dst, layer in zip(net, src):
        dst.load_state_dict(layer.state_dict())
    buf = io.BytesIO()
    torch.save(net.state_dict(), buf)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out_dir / "policy.pt", buf.getvalue())
    spec = {
        "features_version": FEATURES_VERSION,
        "features": list(FEATURE_NAMES),
        "hidden": hidden,
        "activation": activation,
        "action": {"unit": [-1.0, 1.0], "accel_mps2": [ACCEL_LOW, ACCEL_HIGH]},
        **(extra or {}),
    }
    atomic_write_text(out_dir / "policy.json", json.dumps(spec, indent=1))
    return out_dir / "policy.pt"


class MlpPolicy:
    """A loaded policy: :func:`features` in, unit action out (deterministic: the Gaussian's mean)."""

    def __init__(self, path: Path) -> None:
        import torch  # lazy: torch takes seconds to import; only a process that trains or drives a policy needs it

        path = Path(path)
        spec_file, weights = path / "policy.json", path / "policy.pt"
        try:
            spec = json.loads(spec_file.read_text())
            if spec.get("features_version") != FEATURES_VERSION:
                raise ValueError(f"features_version {spec.get('features_version')} != {FEATURES_VERSION}")
            self.net = _build(spec["hidden"], spec["activation"])
            self.net.load_state_dict(torch.load(weights, map_location="cpu", weights_only=True))
        except (OSError, ValueError, KeyError, RuntimeError, json.JSONDecodeError) as err:
            raise ConfigError(
                f"PPO policy {path}: {type(err).__name__}: {err}",
                "train one with `python agents/train_ppo.py --out DIR` or pass policy=DIR",
            ) from None
        self.spec = spec
        self.path = path

    def __call__(self, x: np.ndarray) -> float:
        import torch  # lazy: as in __init__ (already loaded there)

        with torch.no_grad():
            return float(self.net(torch.as_tensor(x, dtype=torch.float32).reshape(1, -1))[0, 0])


class PolicyAgent:
    """A :mod:`tlsim.planning` agent that drives with a :class:`MlpPolicy` (for ``tlsim.run --agent ppo``)."""

    wants_ground_truth = False

    def __init__(self, policy: MlpPolicy, name: str = "ppo") -> None:
        self.policy, self.name = policy, name
        self._t0: Optional[float] = None

    def reset(self) -> None:
        self._t0 = None

    def act(self, obs) -> float:
        if self._t0 is None:
            self._t0 = obs.t_s
        return to_acceleration(self.policy(features(state_observation(obs, self._t0))))
