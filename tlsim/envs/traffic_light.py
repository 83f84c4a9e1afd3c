"""``tlsim/TrafficLight-v0``: does a planner stop correctly at traffic lights, given realistic perception?

## Description
The ego drives its route through a SUMO-simulated, signal-controlled scene (default cross4)
while an agent commands its longitudinal acceleration. Perception of the ego-lane signal uses
the names of ``tlsim.run --perception`` (:mod:`tlsim.loop.names`): ``truth`` (the true state;
no rendering, fastest), ``noisy`` (a seeded error model -- confusion per distance bin, dropouts,
stickiness, latency -- fitted from closed-loop selector output and shipped in
``tlsim/recognition/data/noisy_oracle.json`` with its provenance; no rendering), ``none`` (the
planner sees UNKNOWN), ``gt-boxes`` (camera, ground-truth boxes, the HD-map selector),
``vitlr1/3/5`` (camera, ViTLR and the selector: the full stack) or a path to a recognizer ``.py``.
Frames are rendered for camera perceptions, ``camera`` observations or ``render_mode="rgb_array"``.
Each reset builds its episode with :func:`tlsim.loop.build` from :meth:`TrafficLightEnv.episode_spec`;
scoring is the same judge as ``python -m tlsim.run``.

## Action space
``continuous`` (default): ``Box([-6], [3])`` longitudinal acceleration [m/s^2]. A finite value
outside the box is clipped to [-6, 3] (documented, not an error: a Gaussian policy's samples
overshoot); NaN, infinite, or anything but one number raises :class:`~tlsim.errors.TlsimError`.
The ego never reverses: a deceleration that would stop it within the step is cut to stop it exactly.
``discrete``: ``Discrete(3)`` meta-actions brake / hold / accelerate, mapped to
``config["action"]["accelerations"]`` [m/s^2]; an integer outside ``[0, n)`` raises ``TlsimError``.

## Observation space
``state``: a ``Dict`` of float32 arrays of shape (1,) unless noted, each clipped to its box:

| key | unit | box | meaning |
| --- | --- | --- | --- |
| ``speed`` | m/s | [0, 40] | ego speed |
| ``acceleration`` | m/s^2 | [-10, 10] | the acceleration applied last step |
| ``stop_distance`` | m | [-50, 1000] | front bumper to the next signalized stop line on the route, from localization (1000: none ahead; negative for the first 3 m past a line) |
| ``signal`` (6,) | - | {0, 1} | one-hot perceived ego-lane state: RED, YELLOW, RED_YELLOW, GREEN, OFF, UNKNOWN |
| ``signal_confidence`` | - | [0, 1] | perception's calibrated confidence (0 for UNKNOWN) |
| ``signal_age`` | s | [0, 100] | since the state was last confirmed (100: never) |
| ``leader_gap`` | m | [0, 1000] | bumper gap to the vehicle ahead within 150 m (1000: none) |
| ``leader_speed`` | m/s | [0, 40] | its speed (0: none) |
| ``speed_limit`` | m/s | [0, 40] | of the current lane |
| ``time`` | s | [0, 1e5] | since the episode began |

``camera`` adds ``image``: uint8 (384, 640, 3) RGB, the ego camera (640x384, 40 deg FOV).
:func:`state_observation` builds the dict from a :class:`~tlsim.planning.Observation`; agents
that run a policy trained here inside ``tlsim.run`` use it too. ``env.unwrapped.last_observation``
is the planner observation behind the latest one, so a ``tlsim.planning`` agent can drive the env.

## Rewards
Per step, with the weights in ``config["reward"]``: ``progress`` x metres driven along the route,
``-comfort`` x |change of acceleration| [m/s^2], ``-speeding`` x metres per second over the lane's
speed limit (0 by default: the judge does not score speed, but a learner paid for progress will
otherwise speed), and for each judge event this step
``-red_violation``, ``-amber_violation``, ``-collision``, ``-false_stop``, ``-hard_brake`` and
``+stopped_correctly``. The per-term breakdown is ``info["rewards"]`` (highway-env's convention;
the reward is its sum); the judge's events are ``info["events"]``, its running summary
``info["judge"]`` (score, counts, route completion), at the episode's end ``info["selector"]``
(selector accuracy, false-go frames and events, green-start delays), and ``info["true_state"]``/``info["t_s"]``
the true ego-lane state and simulation time. ``reset`` returns ``info`` with ``seed`` (the
episode seed used) and ``route`` (SUMO edges).

## Cost
``info["cost"]`` is the step's safety cost for constrained RL, in the Safety-Gymnasium / OmniSafe
convention (a non-negative number per step, kept apart from the reward; a Lagrangian method bounds
its episode sum): with the weights in ``config["cost"]``, 1 per red-light violation and, by
default, 0.5 per amber violation, 1 per collision and 0.1 per hard-braking event. Its breakdown is
``info["costs"]``. A clean episode costs 0. ``agents/train_lagrangian.py`` trains PPO on SB3 against
a cost budget with it (a dual-ascent multiplier on the reward).

## Episode end
Terminates when the ego reaches its route's end, on a collision, and on a red-light violation
when ``terminate_on_red``. Truncates ``time_limit_s`` seconds after the ego departs. A SUMO
failure during ``step`` raises :class:`~tlsim.errors.TrafficError` and closes the simulation;
``reset()`` starts a fresh one.

## Arguments
``gymnasium.make("tlsim/TrafficLight-v0", config={...}, render_mode="rgb_array")``; ``config``
overrides :meth:`TrafficLightEnv.default_config` key by key (nested dicts merge; an unknown key,
or a value of the wrong type or out of range, is a :class:`~tlsim.errors.ConfigError` naming the key):

| key | default | meaning |
| --- | --- | --- |
| ``scene`` | ``"cross4"`` | scene name, folder, ``scene.yaml``, ``.sumocfg`` or ``.net.xml`` (as ``tlsim.run --scene``) |
| ``seed`` | ``None`` | episode seed when ``reset(seed=None)``; ``None`` draws one from the env's RNG |
| ``conditions`` | ``None`` | conditions preset or YAML file (rendering, and localization noise in every mode); ``None``: the scene's |
| ``ego`` | ``"scene"`` | ``"scene"``: the scene's ego route; ``"random"``: a seeded signalized approach 220 m long |
| ``ego_depart_s`` | ``10.0`` | random ego's departure [s]: a time, or ``[lo, hi]`` drawn with the episode seed |
| ``traffic_density`` | ``1.0`` | SUMO ``--scale`` of the scene's traffic |
| ``observation.type`` | ``"state"`` | ``"state"`` or ``"camera"`` |
| ``action.type`` | ``"continuous"`` | ``"continuous"`` or ``"discrete"`` |
| ``action.accelerations`` | ``[-4, 0, 2]`` | discrete meta-actions [m/s^2] |
| ``perception`` | ``"noisy"`` | ``"truth"``, ``"noisy"``, ``"none"``, ``"gt-boxes"``, ``"vitlr1"``, ``"vitlr3"``, ``"vitlr5"`` or a recognizer ``.py`` |
| ``perception_args`` | ``{}`` | keyword arguments of a recognizer file's ``make_recognizer`` |
| ``backend`` | ``"int8"`` | ViTLR runtime (``int8``: rknn's INT8 graph in onnxruntime; ``rknn``, the simulator, the reference; ``onnx``, ``torch``) |
| ``perception_backend`` | ``None`` | deprecated name of ``backend`` |
| ``noise_params`` | ``None`` | ``noisy`` parameter JSON; ``None``: the shipped fit |
| ``reward.progress`` | ``0.05`` | per metre along the route [1/m] |
| ``reward.comfort`` | ``0.02`` | per m/s^2 of acceleration change |
| ``reward.red_violation`` | ``10.0`` | per red-light violation |
| ``reward.amber_violation`` | ``3.0`` | per amber violation |
| ``reward.collision`` | ``10.0`` | per collision |
| ``reward.false_stop`` | ``1.0`` | per false stop |
| ``reward.hard_brake`` | ``0.5`` | per hard-braking event (< -4 m/s^2) |
| ``reward.stopped_correctly`` | ``1.0`` | per correct stop (bonus) |
| ``reward.speeding`` | ``0.0`` | per step, per m/s over the lane's speed limit |
| ``cost.red_violation`` | ``1.0`` | safety cost per red-light violation (``info["cost"]``) |
| ``cost.amber_violation`` | ``0.5`` | per amber violation |
| ``cost.collision`` | ``1.0`` | per collision |
| ``cost.hard_brake`` | ``0.1`` | per hard-braking event |
| ``time_limit_s`` | ``60.0`` | episode length after the ego departs [s] |
| ``terminate_on_red`` | ``False`` | end the episode at a red-light violation |
| ``renderer`` | ``"auto"`` | ``"auto"``, ``"egl"`` or ``"tiny"`` (when frames are rendered) |
| ``pipeline`` | ``"auto"`` | ``"auto"``/``"on"``: render and run ViTLR in worker processes that overlap with the env's step; ``"off"``: one process (same results) |

``render()`` returns the ``tlsim.run`` overlay frame (camera with detections, map crosses and
circles, selected vs true state, and the top-down panel). Several envs may live in one process
(a training env and an evaluation env): the first runs SUMO in-process through libsumo, later
ones through TraCI (a ``sumo`` child process each; the same episodes for the same seed). For speed,
vectorise across processes with ``gymnasium.vector.AsyncVectorEnv`` or SB3's ``SubprocVecEnv``.
Seeds: any non-negative integer (``tlsim.seeding``: SUMO's seed is folded into its 31-bit range).
Determinism: the episode seed drives SUMO, the ego route, the noisy model and localization;
the same seed gives the same observations and rewards. Scenes, maps and recognizers are built
once per env and reused across resets (a recognizer is reset each episode), and so are the
camera modes' worker processes: call ``env.close()`` to stop them.

## Version history
* v0: first release. Revised before any tagged release (same id): ``ego_depart_s``; the noisy
  oracle's draws follow the episode seed (they repeated one stream every episode);
  ``last_observation`` and :func:`state_observation`; ``reward.speeding`` (default 0: rewards unchanged).
  tlsim v0.2 (same id, same observations and rewards): perception names shared with ``tlsim.run``
  (``oracle`` -> ``truth``, ``noisy-oracle`` -> ``noisy``, ``vitlr`` -> ``vitlr3``; the old names print a
  deprecation line until v0.3), every perception available (``none``, ``gt-boxes``, ``vitlr1/5``,
  recognizer files with ``perception_args``), ``backend`` (was ``perception_backend``), recognizers
  kept across resets. tlsim v0.3: ViTLR defaults to the ``int8`` backend (it was ``rknn``: the same
  INT8 graph, several times faster; ``backend: "rknn"`` keeps the simulator); ``pipeline``: rendering
  and ViTLR run in worker processes (same observations and rewards), which ``env.close()`` stops.
  tlsim v0.4 (same id, same spaces): camera modes' ``signal_confidence`` is calibrated (a
  probability: ``models/<name>/calibration.json``); the arbiter knows the signal programs and
  confirms every change into GREEN (the perceived state differs from v0.3 around misreads);
  ``info["selector"]`` (at the episode's end) reports false-go frames and green-start delays.
  tlsim v0.6 (same id, same spaces and rewards): ``info["cost"]``/``info["costs"]`` and
  ``config["cost"]``; any non-negative seed (2**31 and above were a SUMO error); several envs in
  one process (later ones run SUMO through TraCI, with the same episodes); every config value is
  type-checked (a wrong type was a ``TypeError`` later).
"""

from __future__ import annotations

import copy
import math
from typing import Optional

import cv2
import gymnasium as gym
import numpy as np
from gymnasium import spaces

from tlsim.envs.config_check import check_config
from tlsim.errors import ConfigError, TlsimError
from tlsim.loop import EgoOverride, EpisodeSpec, ExternalAgent, Resources, build
from tlsim.loop.names import canonical_perception, check_backend, deprecated
from tlsim.loop.recorder import compose_frame
from tlsim.signals import SignalState

NONE_DISTANCE_M = 1000.0


def _merge(base: dict, override: dict, path: str = "") -> dict:
    out = copy.deepcopy(base)
    for key, value in (override or {}).items():
        full = f"{path}{key}"
        if key not in base:
            raise ConfigError(
                f"TrafficLight-v0 config: unknown key '{full}'", f"valid keys here are: {', '.join(base)}"
            )
        if isinstance(base[key], dict) and base[key] and isinstance(value, dict):
            out[key] = _merge(base[key], value, full + ".")
        elif isinstance(base[key], dict) and base[key]:
            raise ConfigError(
                f"TrafficLight-v0 config: '{full}' {value!r} is not a mapping",
                f"pass a dict with keys {', '.join(base[key])}",
            )
        else:
            out[key] = value
    return out


class TrafficLightEnv(gym.Env):
    """See the module docstring: it is the manual."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 15}

    def __init__(self, config: Optional[dict] = None, render_mode: Optional[str] = None) -> None:
        if config is not None and not isinstance(config, dict):
            raise ConfigError(f"TrafficLight-v0 config {config!r} is not a mapping", "pass config={...} as a dict")
        self.config = _merge(self.default_config(), config or {})
        check_config(self.config, self.default_config())
        if render_mode not in (None, "rgb_array"):
            raise ConfigError(f"render_mode {render_mode!r} is not supported", "use render_mode='rgb_array' or None")
        self.render_mode = render_mode
        c = self.config
        if c["observation"]["type"] not in ("state", "camera"):
            raise ConfigError(f"observation.type {c['observation']['type']!r} is unknown", "use 'state' or 'camera'")
        if c["action"]["type"] not in ("continuous", "discrete"):
            raise ConfigError(f"action.type {c['action']['type']!r} is unknown", "use 'continuous' or 'discrete'")
        c["perception"] = canonical_perception(c["perception"], "env", "TrafficLight-v0 config 'perception'")
        if c["perception_backend"] is not None:
            deprecated("config key 'perception_backend'", "'backend'", "TrafficLight-v0")
            c["backend"] = c["perception_backend"]
        check_backend(c["backend"], "TrafficLight-v0 config 'backend'")
        if c["ego"] not in ("scene", "random"):
            raise ConfigError(f"ego {c['ego']!r} is unknown", "use 'scene' or 'random'")
        d = c["ego_depart_s"]
        if not (isinstance(d, (int, float)) and d >= 0) and not (
            isinstance(d, (list, tuple)) and len(d) == 2 and 0 <= float(d[0]) <= float(d[1])
        ):
            raise ConfigError(
                f"ego_depart_s {d!r} is not a time or a [lo, hi] range", "pass seconds >= 0, e.g. 10.0 or [0.0, 100.0]"
            )
        for kind, weight in c["cost"].items():
            if isinstance(weight, bool) or not isinstance(weight, (int, float)) or not 0 <= weight < math.inf:
                raise ConfigError(f"cost.{kind} {weight!r} is not a weight >= 0", "pass a finite number >= 0")
        if not c["time_limit_s"] > 0:
            raise ConfigError("time_limit_s must be > 0", "set a positive time limit")
        obs = {
            "speed": spaces.Box(0.0, 40.0, (1,), np.float32),
            "acceleration": spaces.Box(-10.0, 10.0, (1,), np.float32),
            "stop_distance": spaces.Box(-50.0, NONE_DISTANCE_M, (1,), np.float32),
            "signal": spaces.Box(0.0, 1.0, (len(SignalState),), np.float32),
            "signal_confidence": spaces.Box(0.0, 1.0, (1,), np.float32),
            "signal_age": spaces.Box(0.0, 100.0, (1,), np.float32),
            "leader_gap": spaces.Box(0.0, NONE_DISTANCE_M, (1,), np.float32),
            "leader_speed": spaces.Box(0.0, 40.0, (1,), np.float32),
            "speed_limit": spaces.Box(0.0, 40.0, (1,), np.float32),
            "time": spaces.Box(0.0, 1e5, (1,), np.float32),
        }
        if c["observation"]["type"] == "camera":
            obs["image"] = spaces.Box(0, 255, (384, 640, 3), np.uint8)
        self.observation_space = spaces.Dict(obs)
        if c["action"]["type"] == "continuous":
            self.action_space = spaces.Box(-6.0, 3.0, (1,), np.float32)
        else:
            self.action_space = spaces.Discrete(len(c["action"]["accelerations"]))
        self._resources = Resources()
        self.loop = None
        self._last_record = None
        self._obs = None

    @staticmethod
    def default_config() -> dict:
        """The default configuration (highway-env style); ``config=`` overrides it key by key."""
        return {
            "scene": "cross4",
            "seed": None,
            "conditions": None,
            "ego": "scene",
            "ego_depart_s": 10.0,
            "traffic_density": 1.0,
            "observation": {"type": "state"},
            "action": {"type": "continuous", "accelerations": [-4.0, 0.0, 2.0]},
            "perception": "noisy",
            "perception_args": {},
            "backend": "int8",
            "perception_backend": None,
            "noise_params": None,
            "reward": {
                "progress": 0.05,
                "comfort": 0.02,
                "red_violation": 10.0,
                "amber_violation": 3.0,
                "collision": 10.0,
                "false_stop": 1.0,
                "hard_brake": 0.5,
                "stopped_correctly": 1.0,
                "speeding": 0.0,
            },
            "cost": {"red_violation": 1.0, "amber_violation": 0.5, "collision": 1.0, "hard_brake": 0.1},
            "time_limit_s": 60.0,
            "terminate_on_red": False,
            "renderer": "auto",
            "pipeline": "auto",
        }

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        c = self.config
        ep_seed = (
            seed
            if seed is not None
            else (c["seed"] if c["seed"] is not None else int(self.np_random.integers(2**31 - 1)))
        )
        if self.loop is not None:
            self.loop.close()
        self.loop = build(self.episode_spec(ep_seed), agent=ExternalAgent(), resources=self._resources)
        self.loop.reset()
        self._t0 = self.loop.time_s
        self._progress = 0.0
        self._last_accel = 0.0
        self._obs = self.loop.observe()
        return self._observation(self._obs), {"seed": ep_seed, "route": list(self.loop.route)}

    def episode_spec(self, ep_seed: int) -> EpisodeSpec:
        """The episode of ``reset(seed=ep_seed)``: the config as an :class:`~tlsim.loop.EpisodeSpec`."""
        c = self.config
        random_ego = c["ego"] == "random"
        return EpisodeSpec(
            scene=c["scene"],
            agent=None,
            perception=c["perception"],
            perception_args=c["perception_args"],
            backend=c["backend"],
            noise_params=c["noise_params"],
            conditions=c["conditions"] or None,
            seed=ep_seed,
            duration_s=c["time_limit_s"],
            renderer=c["renderer"],
            traffic_scale=float(c["traffic_density"]),
            ego_source=c["ego"],
            ego_approach_m=220.0,
            ego=EgoOverride(depart_s=self._depart_s(ep_seed)) if random_ego else EgoOverride(),
            frames=c["observation"]["type"] == "camera" or self.render_mode == "rgb_array",
            pipeline=c["pipeline"],
        )

    def step(self, action):
        if self.loop is None or self.loop.closed:
            raise TlsimError("step() called before reset() (or after a failure)", "call env.reset() first")
        accel = self._accel(action)
        c = self.config
        try:
            rec = self.loop.apply(accel)
        except TlsimError:
            self.loop.close()
            raise
        self._last_record = rec
        progress = self.loop.progress_m
        w = c["reward"]
        rewards = {
            "progress": w["progress"] * (progress - self._progress),
            "comfort": -w["comfort"] * abs(rec.accel_mps2 - self._last_accel),
            "speeding": -w["speeding"] * max(0.0, rec.speed_mps - self._obs.speed_limit_mps),
        }
        self._progress, self._last_accel = progress, rec.accel_mps2
        kinds = [e.kind for e in rec.events]
        for kind in ("red_violation", "amber_violation", "collision", "false_stop", "hard_brake"):
            rewards[kind] = -w[kind] * kinds.count(kind)
        rewards["stopped_correctly"] = w["stopped_correctly"] * kinds.count("stopped_correctly")
        reward = float(sum(rewards.values()))
        costs = {kind: float(weight) * kinds.count(kind) for kind, weight in c["cost"].items()}
        terminated = bool(
            self.loop.arrived or "collision" in kinds or (c["terminate_on_red"] and "red_violation" in kinds)
        )
        truncated = bool(not terminated and self.loop.elapsed_s >= c["time_limit_s"] - 1e-9)
        if not (terminated or truncated):
            self._obs = self.loop.observe()
        info = {
            "cost": float(sum(costs.values())),
            "costs": costs,
            "rewards": rewards,
            "events": [e.to_dict() for e in rec.events],
            "judge": self.loop.judge_summary(),
            "true_state": None if rec.true_state is None else rec.true_state.name,
            "t_s": rec.t_s,
        }
        if terminated or truncated:
            info["selector"] = self.loop.stats.summary()
        return self._observation(self._obs), reward, terminated, truncated, info

    @property
    def last_observation(self):
        """The planner :class:`~tlsim.planning.Observation` behind the latest observation (``None`` before reset).

        Lets a ``tlsim.planning`` agent (``agent.act(env.unwrapped.last_observation)``) drive the env
        on exactly the perception the env's own observation came from.
        """
        return self._obs if self.loop is not None else None

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        rec = self._last_record
        frame = self.loop.last_frame if self.loop is not None else None
        if rec is None or frame is None:
            return np.zeros((384, 640 + 260, 3), np.uint8)
        # The latest frame under the latest applied step's detections and state.
        return cv2.cvtColor(compose_frame(self.loop.hdmap, rec, image=frame.image), cv2.COLOR_BGR2RGB)

    def close(self) -> None:
        """End the episode and stop the worker processes of the camera modes."""
        try:
            if self.loop is not None:
                self.loop.close()
                self.loop = None
        finally:
            self._resources.close()

    # ------------------------------------------------------------------ helpers
    def _depart_s(self, ep_seed: int) -> float:
        """The random ego's departure time [s]: fixed, or drawn from ``[lo, hi]`` with the episode seed.

        A drawn departure puts the ego at the line in every phase of the signal cycle (red, yellow,
        green, with or without a queue); a fixed one meets the same phase each episode.
        """
        d = self.config["ego_depart_s"]
        if isinstance(d, (int, float)):
            return float(d)
        lo, hi = (float(x) for x in d)
        # Its own stream: the route draw keeps using the plain seed, as in earlier versions.
        return float(np.random.default_rng([ep_seed, 7919]).uniform(lo, hi))

    def _accel(self, action) -> float:
        if self.config["action"]["type"] == "discrete":
            try:
                k = int(np.asarray(action).reshape(-1)[0])
            except (TypeError, ValueError, IndexError):
                k = -1
            if not self.action_space.contains(k):
                raise TlsimError(f"action {action!r} is not in {self.action_space}", "pass an integer meta-action")
            return float(self.config["action"]["accelerations"][k])
        try:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            a = np.array([np.nan, np.nan])  # not numeric: reported below like any other bad action
        if a.shape != (1,) or not np.isfinite(a[0]):
            raise TlsimError(
                f"action {action!r} is not one finite acceleration", "pass a finite float in [-6, 3] m/s^2"
            )
        return float(np.clip(a[0], -6.0, 3.0))

    def _observation(self, o) -> dict:
        image = None
        if self.config["observation"]["type"] == "camera":
            frame = self.loop.last_frame
            image = frame.image if frame is not None else np.zeros((384, 640, 3), np.uint8)
        return state_observation(o, self._t0, image)


def state_observation(o, t0_s: float, image: Optional[np.ndarray] = None) -> dict:
    """The env's observation dict from a planner :class:`~tlsim.planning.Observation`.

    This is the one builder: the env uses it, and so does any agent that runs a policy trained on
    the env inside ``tlsim.run`` (``agents/ppo.py``), so both see the same numbers.

    Args:
        o: the planner observation.
        t0_s: simulation time [s] the episode began (``time`` is ``o.t_s - t0_s``).
        image: the RGB frame for ``camera`` observations (added as ``image`` when given).
    """
    one_hot = np.zeros(len(SignalState), np.float32)
    one_hot[int(o.signal_state)] = 1.0

    def box(v, lo, hi):
        return np.array([min(max(float(v), lo), hi)], np.float32)

    out = {
        "speed": box(o.speed_mps, 0, 40),
        "acceleration": box(o.accel_mps2, -10, 10),
        "stop_distance": box(NONE_DISTANCE_M if o.stop_distance_m is None else o.stop_distance_m, -50, NONE_DISTANCE_M),
        "signal": one_hot,
        "signal_confidence": box(o.signal_confidence, 0, 1),
        "signal_age": box(100.0 if not math.isfinite(o.signal_age_s) else o.signal_age_s, 0, 100),
        "leader_gap": box(NONE_DISTANCE_M if o.leader_gap_m is None else o.leader_gap_m, 0, NONE_DISTANCE_M),
        "leader_speed": box(0.0 if o.leader_speed_mps is None else o.leader_speed_mps, 0, 40),
        "speed_limit": box(o.speed_limit_mps, 0, 40),
        "time": box(max(o.t_s - t0_s, 0.0), 0, 1e5),
    }
    if image is not None:
        out["image"] = image
    return out
