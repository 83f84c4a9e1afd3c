"""``build(spec)``: the one place an episode is put together.

scene -> map -> ego route -> conditions -> agent -> recognizer -> sensing -> :class:`ClosedLoop`.
Nothing is patched after construction. :class:`Resources` keeps scenes, maps and recognizers
across episodes of one process (the env resets hundreds of times; the RKNN build takes a minute).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Callable, Optional

from tlsim.errors import SceneError
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.routes import auto_ego_route
from tlsim.loop.closed_loop import ClosedLoop, EpisodeWorld
from tlsim.loop.names import VITLR_MODELS, uses_camera
from tlsim.loop.rig_sensing import BothSensing, RigSensing
from tlsim.loop.scene_ref import load_scene_ref
from tlsim.loop.sensing import CameraSensing, ErrorModelSensing, NoSensing, Sensing
from tlsim.loop.spec import EpisodeSpec
from tlsim.loop.workers import WORKER_THREADS, RecognizerRecipe, WorkerPool
from tlsim.planning import load_agent
from tlsim.recognition.noise_model import NoisyOracle, NoisyOracleParams, TrueState
from tlsim.render.presets import load_conditions
from tlsim.render.rig import Rig
from tlsim.scenes.loader import Scene
from tlsim.scenes.schema import Conditions, EgoRoute


class ExternalAgent:
    """Stands in for an agent when the caller feeds the actions (the env calls ``apply``)."""

    name, wants_ground_truth = "env", False

    def reset(self) -> None:
        pass

    def act(self, obs) -> float:  # pragma: no cover - callers of an external agent use apply()
        raise RuntimeError("an externally driven episode takes its actions through apply()")


#: Worker pools (each a render and a recognition process) a :class:`Resources` keeps alive.
MAX_POOLS = 2
#: Episodes a worker pool serves before it is replaced by a fresh one: pybullet's EGL plugin
#: keeps 0.3-0.5 MiB of every world built in a process (docs/experiments.md, 15.3 and 15.5), so
#: the render worker would grow without bound; 40 holds it within about 4 % of its size after
#: the first episode, at about 5 s of restart per 40 episodes (about 25 min of camera-mode env).
POOL_EPISODES = 40


class Resources:
    """Scenes, maps, recognizers and worker processes reused by the episodes of one process.

    A recognizer is reset at the start of every episode, so reusing one gives the same
    detections as building it afresh. :meth:`close` stops the worker processes (the env calls
    it from ``env.close()``); it is also a context manager.
    """

    def __init__(self) -> None:
        self._scenes: dict = {}
        self._maps: dict = {}
        self._recognizers: dict = {}
        self._pools: dict = {}

    def workers(self, recipe: Optional[RecognizerRecipe], progress=None) -> WorkerPool:
        """The worker pool that renders, and runs ``recipe``'s recognizer if given (started once)."""
        key = repr(recipe)  # recipe arguments from YAML may be lists, which do not hash
        pool = self._pools.pop(key, None)
        if pool is None or pool.broken or pool.episodes >= POOL_EPISODES:
            if pool is not None:
                pool.close()
            pool = WorkerPool(recipe, progress)
        pool.episodes += 1
        self._pools[key] = pool  # the most recently used last
        while len(self._pools) > MAX_POOLS:  # a suite worker meets many recognizers: keep the latest
            self._pools.pop(next(iter(self._pools))).close()
        return pool

    def close(self) -> None:
        """Stop every worker process (safe to call twice; the caches stay)."""
        pools, self._pools = self._pools, {}
        for pool in pools.values():
            pool.close()

    def __enter__(self) -> "Resources":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def scene(self, spec: EpisodeSpec) -> Scene:
        key = (spec.scene, spec.occluders, spec.extra_routes, spec.traffic_scale)
        if key not in self._scenes:
            self._scenes[key] = resolve_scene(spec)
        return self._scenes[key]

    def hdmap(self, scene: Scene) -> HDMap:
        key = id(scene)
        if key not in self._maps:
            self._maps[key] = (scene, HDMap.from_scene(scene))  # the scene is held so its id stays unique
        return self._maps[key][1]

    def recognizer(self, spec: EpisodeSpec, progress: Optional[Callable[[str], None]] = None):
        # repr: argument values from YAML may be lists, which do not hash.
        key = (spec.perception, spec.backend, spec.models_dir, repr(sorted(spec.perception_args.items())))
        if key not in self._recognizers:
            self._recognizers[key] = make_recognizer_for(spec, progress)
        return self._recognizers[key]


def build(
    spec: EpisodeSpec,
    *,
    agent=None,
    recognizer=None,
    resources: Optional[Resources] = None,
    progress: Optional[Callable[[str], None]] = None,
) -> ClosedLoop:
    """The closed loop ``spec`` describes, ready to ``run()`` (or ``reset()`` and step).

    Args:
        spec: the episode.
        agent: an agent object to use instead of loading ``spec.agent``.
        recognizer: a recognizer object to use instead of building ``spec.perception``'s (it runs
            in this process).
        resources: reuse scenes, maps, recognizers and worker processes across calls; without
            it, the loop's workers stop when the loop is closed.
        progress: callable(str) for start-up lines (the RKNN build).
    """
    res = resources or Resources()
    scene = res.scene(spec)
    hdmap = res.hdmap(scene)
    ego = resolve_ego(spec, scene, hdmap)
    conditions = resolve_conditions(spec, scene, hdmap, ego)
    if agent is None:
        agent = load_agent(spec.agent, **spec.agent_args) if spec.agent is not None else ExternalAgent()
    frames = uses_camera(spec.perception) or bool(spec.frames)
    rig = spec.rig(scene.spec.cameras)
    workers = None
    # The worker processes render one camera: a rig renders and recognises here.
    if len(rig) == 1 and (spec.pipeline == "on" or (spec.pipeline == "auto" and frames)):
        remote = recognizer is None and in_worker(spec.perception)
        recipe = RecognizerRecipe.from_spec(spec, threads=WORKER_THREADS) if remote else None
        workers = res.workers(recipe, progress)
        if remote:
            recognizer = workers.recognizer
    if recognizer is None and uses_camera(spec.perception):
        recognizer = res.recognizer(spec, progress)
    sensing = make_sensing(spec, recognizer, rig)
    world = EpisodeWorld(
        scene=scene,
        hdmap=hdmap,
        ego=ego,
        conditions=conditions,
        seed=spec.seed,
        duration_s=spec.duration_s if spec.duration_s is not None else scene.spec.duration_s,
        renderer=spec.renderer,
        camera=rig.cameras[0].camera,
        rig=rig,
        frames=frames,
        removed_signals=frozenset(spec.removed_signals),
        leader=spec.leader,
    )
    owned = res if resources is None and workers is not None else None
    return ClosedLoop(world, agent, sensing, keep_frames=spec.outputs.keep_frames, workers=workers, owned=owned)


def in_worker(perception: str) -> bool:
    """A perception whose recognizer runs in a worker process when the loop is pipelined.

    The ViTLR models do. ``gt-boxes`` reads the frame's ground truth, so it runs here (its answer
    is due within the same step anyway); a user's recognizer file runs here too, because its
    detections and state need not survive a trip to another process.
    """
    return perception in VITLR_MODELS


def resolve_scene(spec: EpisodeSpec) -> Scene:
    """The spec's scene with its added occluders, extra route files and traffic scale."""
    scene = load_scene_ref(spec.scene)
    if spec.occluders:
        scene = replace(scene, spec=replace(scene.spec, occluders=scene.spec.occluders + spec.occluders))
    if spec.extra_routes:
        extra = []
        for name in spec.extra_routes:
            path = Path(name)
            if not path.is_file():
                raise SceneError(f"extra route file {path} does not exist", "fix the path (relative to the case file)")
            extra.append(path)
        # After the scene's own route files: SUMO reads them in order and the scene's demand comes first.
        scene = replace(scene, route_files=scene.route_files + tuple(extra))
    if spec.traffic_scale is not None:
        traffic = replace(scene.spec.traffic, scale=float(spec.traffic_scale))
        scene = replace(scene, spec=replace(scene.spec, traffic=traffic))
    return scene


def resolve_ego(spec: EpisodeSpec, scene: Scene, hdmap: HDMap) -> EgoRoute:
    """The ego route: the scene's (or a seeded one), or a seeded random approach, with the spec's overrides."""
    if spec.ego_source == "random":
        depart = spec.ego.depart_s if spec.ego.depart_s is not None else 0.0
        base = auto_ego_route(hdmap, spec.seed, approach_m=spec.ego_approach_m, depart_s=depart)
    else:
        base = scene.spec.ego or auto_ego_route(hdmap, spec.seed)
    changes = {k: v for k, v in vars(spec.ego).items() if v is not None}
    return replace(base, **changes)


def resolve_conditions(spec: EpisodeSpec, scene: Scene, hdmap: HDMap, ego: EgoRoute) -> Conditions:
    """The scene's conditions with the spec's preset or file, and its localization model, applied."""
    cond = scene.spec.conditions
    if spec.conditions:
        # Glare puts the sun ahead of the ego: its heading at the end of its start lane.
        lane = hdmap.lanes.get(ego.start_lane)
        cond = load_conditions(spec.conditions, cond, lane.heading_at_end() if lane is not None else 0.0)
    if spec.localization_noise is not None:
        cond = replace(cond, localization_noise=spec.localization_noise)
    if spec.condition_tweaks is not None:
        cond = spec.condition_tweaks.apply(cond)
    return cond


def make_recognizer_for(spec: EpisodeSpec, progress: Optional[Callable[[str], None]] = None):
    """The recognizer of a camera perception: built-in by name, or a user's file by path."""
    return RecognizerRecipe.from_spec(spec).make(progress)


def make_sensing(spec: EpisodeSpec, recognizer=None, rig: Optional[Rig] = None) -> Sensing:
    """The sensing for ``spec.perception``; camera perceptions need ``recognizer``; a ``rig`` of
    two or more cameras reads the one the HD map picks (:class:`~tlsim.loop.rig_sensing.RigSensing`)."""
    name = spec.perception
    if name == "none":
        return NoSensing()
    if name == "truth":
        return ErrorModelSensing(TrueState(), name)
    if name == "noisy":
        params = NoisyOracleParams.load(spec.noise_params) if spec.noise_params else None
        return ErrorModelSensing(NoisyOracle(params), name)
    # A recognizer with an NPU timing model (ViTLR), or any recognizer given an NPU latency, answers
    # late; others (gt-boxes) at once.
    timed = callable(getattr(recognizer, "npu_latency_s", None)) or spec.npu.latency_s is not None
    pipeline = spec.npu.pipeline() if timed else None
    if rig is not None and len(rig) > 1:
        if spec.camera_mode == "both":
            return BothSensing(recognizer, rig, pipeline, name=name)
        return RigSensing(recognizer, rig, pipeline, name=name)
    return CameraSensing(recognizer, pipeline, name=name)
