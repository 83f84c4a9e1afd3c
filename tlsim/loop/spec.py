"""``EpisodeSpec``: everything that defines one episode, as one frozen, strictly validated value.

Each front-end turns its own input into a spec in one function: :func:`tlsim.run.spec_from_args`
(the CLI), :func:`tlsim.suite.scenario.spec_from_case` (a regression case) and
:meth:`tlsim.envs.traffic_light.TrafficLightEnv.episode_spec` (the env's config). Then
:func:`tlsim.loop.build` makes the loop. Times are seconds, distances metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Mapping, Optional

from tlsim.errors import ConfigError
from tlsim.loop.names import BACKENDS, PERCEPTIONS, is_plugin
from tlsim.recognition.pipeline import POLICIES, PipelineConfig
from tlsim.render.rig import Rig, parse_cameras
from tlsim.scenes.schema import ConditionTweaks, LocalizationNoise, Occluder
from tlsim.traffic.leader import LeaderSpec

RENDERERS = ("auto", "egl", "tiny")
CHIPS = ("rv1126", "rv1126b")
EGO_SOURCES = ("scene", "random")
PIPELINES = ("auto", "on", "off")


#: How a camera rig is read (:class:`EpisodeSpec`'s ``camera_mode``).
CAMERA_MODES = ("select", "both")


@dataclass(frozen=True)
class EgoOverride:
    """Fields that replace the ego route's (``None`` keeps the scene's, or the seeded auto route's)."""

    start_lane: Optional[str] = None
    end_edge: Optional[str] = None
    via_edges: Optional[tuple[str, ...]] = None
    depart_s: Optional[float] = None
    depart_pos_m: Optional[float] = None
    depart_speed_mps: Optional[float] = None


@dataclass(frozen=True)
class NpuSettings:
    """The camera -> NPU timing of recognizers that have an NPU model (ViTLR).

    Attributes:
        chip: ``rv1126`` or ``rv1126b``, whose estimated latency delays the results.
        policy: ``drop`` or ``queue`` frames that arrive while the NPU is busy.
        latency_s: override of the estimated NPU latency per frame [s] (``None``: the estimate).
    """

    chip: str = "rv1126"
    policy: str = "drop"
    latency_s: Optional[float] = None

    def __post_init__(self) -> None:
        if self.chip not in CHIPS:
            raise ConfigError(f"NPU chip '{self.chip}' is unknown", f"use one of: {', '.join(CHIPS)}")
        if self.policy not in POLICIES:
            raise ConfigError(f"NPU policy '{self.policy}' is unknown", f"use one of: {', '.join(POLICIES)}")
        if self.latency_s is not None and not self.latency_s >= 0:
            raise ConfigError(f"NPU latency {self.latency_s} is not >= 0", "pass a latency in seconds >= 0")

    def pipeline(self) -> PipelineConfig:
        return PipelineConfig(npu_latency_s=self.latency_s, chip=self.chip, policy=self.policy)


@dataclass(frozen=True)
class Outputs:
    """What the recorder writes (:mod:`tlsim.loop.recorder`).

    Attributes:
        folder: where; ``None`` writes nothing.
        report: ``report.json``.
        video: ``episode.mp4`` (only when frames are rendered).
        profile: ``profile.png``.
        progress_bar: a progress bar on stderr.
        keep_frames: keep every frame in the result's records (memory: 0.7 MB a frame).
    """

    folder: Optional[str] = None
    report: bool = True
    video: bool = True
    profile: bool = True
    progress_bar: bool = False
    keep_frames: bool = False


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode, from scene to outputs.

    Attributes:
        scene: a scene name, folder, ``scene.yaml``, ``.sumocfg`` or ``.net.xml``;
            ``game:NAME.sumocfg`` (a network shipped with SUMO) or ``netgenerate:NAME``.
        agent: an agent in ``agents/`` or a path to an agent ``.py``; ``None``: the caller feeds
            the actions (the env).
        agent_args: keyword arguments of the agent's ``make_agent``.
        perception: a name of :mod:`tlsim.loop.names` (``none``, ``truth``, ``noisy``,
            ``gt-boxes``, ``vitlr1/3/5``) or a path to a recognizer ``.py``.
        perception_args: keyword arguments of a recognizer file's ``make_recognizer``.
        backend: the ViTLR runtime: ``rknn``, ``onnx`` or ``torch``.
        models_dir: the folder holding ``vitlr1/3/5`` (``None``: the repository's ``models/``).
        noise_params: the ``noisy`` model's parameter JSON (``None``: the shipped fit).
        conditions: a preset name or a conditions YAML file (``None``: the scene's).
        localization_noise: replaces the conditions' localization error model.
        condition_tweaks: single condition values set last (:class:`~tlsim.scenes.schema.ConditionTweaks`).
        seed: drives SUMO, conditions, rendering, sensor noise and localization.
        duration_s: seconds after the ego departs (``None``: the scene's).
        renderer: ``auto``, ``egl`` or ``tiny``.
        npu: the NPU timing (:class:`NpuSettings`).
        removed_signals: traffic lights whose heads the selector's map lacks.
        ego_source: ``scene`` (the scene's ego route, else a seeded one) or ``random`` (a seeded
            signalized approach ``ego_approach_m`` long).
        ego_approach_m: length of the random route's approach [m].
        ego: overrides of the ego route's fields.
        occluders: occluders added to the scene's.
        extra_routes: SUMO route files added to the scene's (before them).
        traffic_scale: SUMO ``--scale`` of the scene's demand (``None``: the scene's; 0: none).
        leader: a scripted vehicle ahead of the ego that runs the light or stops hard
            (:class:`~tlsim.traffic.leader.LeaderSpec`; ``None``: none).
        frames: render camera frames even when the perception needs none (``None``: when it does).
        pipeline: ``auto`` (render, and run ViTLR, in worker processes whenever frames are
            rendered), ``on`` or ``off`` (one process, one stage after the other). Both give the
            same result (:mod:`tlsim.loop.workers`). A rig of two or more cameras runs in one
            process (``auto`` is then ``off``).
        cameras: the camera rig (:func:`tlsim.render.rig.parse_cameras`): ``wide`` (the one 40
            deg camera), ``rig`` (wide + 16 deg telephoto, the HD map picking one per frame), a
            list of camera names, or cameras of one's own; ``None``: the scene's (else wide).
        camera_mode: with a rig, ``select`` (the HD map picks one camera per frame) or ``both``
            (ViTLR reads every camera; one reading per frame kept by Autoware's rule; the NPU
            budget for all the streams is checked).
        outputs: what the recorder writes.
    """

    scene: str = "cross4"
    agent: Optional[str] = "stop_line"
    agent_args: Mapping[str, Any] = field(default_factory=dict)
    perception: str = "vitlr3"
    perception_args: Mapping[str, Any] = field(default_factory=dict)
    backend: str = "rknn"
    models_dir: Optional[str] = None
    noise_params: Optional[str] = None
    conditions: Optional[str] = None
    localization_noise: Optional[LocalizationNoise] = None
    condition_tweaks: Optional[ConditionTweaks] = None
    seed: int = 0
    duration_s: Optional[float] = None
    renderer: str = "auto"
    npu: NpuSettings = field(default_factory=NpuSettings)
    removed_signals: tuple[str, ...] = ()
    ego_source: str = "scene"
    ego_approach_m: float = 200.0
    ego: EgoOverride = field(default_factory=EgoOverride)
    occluders: tuple[Occluder, ...] = ()
    extra_routes: tuple[str, ...] = ()
    traffic_scale: Optional[float] = None
    leader: Optional[LeaderSpec] = None
    frames: Optional[bool] = None
    pipeline: str = "auto"
    cameras: Any = None
    camera_mode: str = "select"
    outputs: Outputs = field(default_factory=Outputs)

    def rig(self, scene_cameras: Any = None) -> Rig:
        """The episode's camera rig: its own ``cameras``, else the scene's (``scene_cameras``), else wide."""
        value = self.cameras if self.cameras is not None else scene_cameras
        return parse_cameras(value, "episode spec: cameras" if self.cameras is not None else "scene cameras")

    def __post_init__(self) -> None:
        # Frozen all the way down: the agent's arguments cannot change under a built loop.
        object.__setattr__(self, "agent_args", MappingProxyType(dict(self.agent_args)))
        object.__setattr__(self, "perception_args", MappingProxyType(dict(self.perception_args)))
        object.__setattr__(self, "removed_signals", tuple(self.removed_signals))
        object.__setattr__(self, "occluders", tuple(self.occluders))
        object.__setattr__(self, "extra_routes", tuple(str(p) for p in self.extra_routes))
        if isinstance(self.cameras, list):
            object.__setattr__(self, "cameras", tuple(self.cameras))
        self._validate()

    def _validate(self) -> None:
        def bad(what: str, fix: str) -> None:
            raise ConfigError(f"episode spec: {what}", fix)

        if not isinstance(self.scene, str) or not self.scene:
            bad(f"scene {self.scene!r} is not a name or path", "pass a scene name such as cross4, or a path")
        if self.agent is not None and (not isinstance(self.agent, str) or not self.agent):
            bad(f"agent {self.agent!r} is not a name or path", "pass an agent name such as stop_line, or a path")
        if self.perception not in PERCEPTIONS and not is_plugin(str(self.perception)):
            bad(
                f"unknown perception '{self.perception}'",
                f"use one of: {', '.join(PERCEPTIONS)}, or a path to a recognizer .py file",
            )
        if self.backend not in BACKENDS:
            bad(f"unknown backend '{self.backend}'", f"use one of: {', '.join(BACKENDS)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            bad(f"seed {self.seed!r} is not an integer >= 0", "pass a non-negative integer seed")
        if self.duration_s is not None and not (
            isinstance(self.duration_s, (int, float)) and 0 < self.duration_s < math.inf
        ):
            bad(f"duration {self.duration_s} is not a positive finite time", "pass a duration in seconds > 0")
        if self.renderer not in RENDERERS:
            bad(f"renderer '{self.renderer}' is unknown", f"use one of: {', '.join(RENDERERS)}")
        if self.pipeline not in PIPELINES:
            bad(f"pipeline '{self.pipeline}' is unknown", f"use one of: {', '.join(PIPELINES)}")
        if self.ego_source not in EGO_SOURCES:
            bad(f"ego source '{self.ego_source}' is unknown", f"use one of: {', '.join(EGO_SOURCES)}")
        if not self.ego_approach_m > 0:
            bad(f"ego approach {self.ego_approach_m} m is not positive", "pass an approach length in metres > 0")
        if self.traffic_scale is not None and not self.traffic_scale >= 0:
            bad(f"traffic scale {self.traffic_scale} is negative", "pass a demand multiplier >= 0 (0: no traffic)")
        if self.conditions is not None and (not isinstance(self.conditions, str) or not self.conditions):
            bad(
                f"conditions {self.conditions!r} is not a preset name or a YAML path",
                "pass e.g. night, or a .yaml file",
            )
        rig = parse_cameras(self.cameras, "episode spec: cameras")
        if self.camera_mode not in CAMERA_MODES:
            bad(f"camera mode '{self.camera_mode}' is unknown", f"use one of: {', '.join(CAMERA_MODES)}")
        if len(rig) > 1 and self.pipeline == "on":
            bad("pipeline 'on' with a camera rig", "a rig runs in one process: use pipeline off or auto")
        for name in ("npu", "ego", "outputs"):
            expected = {"npu": NpuSettings, "ego": EgoOverride, "outputs": Outputs}[name]
            if not isinstance(getattr(self, name), expected):
                bad(
                    f"{name} is a {type(getattr(self, name)).__name__}, not a {expected.__name__}",
                    f"pass tlsim.loop.spec.{expected.__name__}(...)",
                )
