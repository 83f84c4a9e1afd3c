"""The closed loop, one step at a time: traffic -> render -> perceive -> select -> plan -> act -> judge.

:class:`ClosedLoop` owns one SUMO session and one renderer (one per process). Each camera
step (1/15 s, SUMO's 0.067 s):

1. SUMO advances; the ego's pose set at the previous step is already in it, so traffic reacts.
2. Vehicles are mirrored into pybullet and the ego camera frame is rendered with ground truth.
3. The recognizer turns the frame into detections.
4. The localizer perturbs the true pose; the HD-map selector projects the governing heads with
   the estimated pose and picks the ego-lane state.
5. The agent sees an :class:`~tlsim.planning.Observation` and returns an acceleration.
6. The ego (highway-env kinematics) integrates it and is mirrored into SUMO.
7. The judge scores the step from ground truth; the selector's accuracy is counted.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Optional

import numpy as np

from tlsim.ego.localization import Localizer
from tlsim.ego.vehicle import EgoVehicle
from tlsim.errors import TrafficError
from tlsim.hdmap.map import HDMap, lane_position
from tlsim.hdmap.routes import auto_ego_route
from tlsim.judge import Judge, JudgeSample
from tlsim.planning.interface import Observation, checked_action
from tlsim.recognition.pipeline import NpuPipeline, PipelineConfig
from tlsim.render.camera import Camera, Pose
from tlsim.render.renderer import Frame, Renderer
from tlsim.scenes.loader import Scene
from tlsim.scenes.schema import Conditions, EgoRoute
from tlsim.selector import EgoLaneSelector, SelectorConfig, SelectorOutput, SelectorStats
from tlsim.signals import SignalState
from tlsim.traffic.session import SessionConfig, TrafficSession


#: The selector's accuracy is scored on frames with the stop line at most this far ahead [m].
SELECTOR_RANGE_M = 120.0
#: After its front bumper crosses a stop line, the ego is still governed by it for this long [m]
#: (a negative stop distance), so a stop just past the line is a stop for that line.
PAST_LINE_M = 3.0


@dataclass
class StepRecord:
    """What one step produced (for reports, video and profile plots)."""

    t_s: float
    x_m: float
    y_m: float
    yaw_rad: float
    speed_mps: float
    accel_mps2: float
    stop_distance_m: Optional[float]
    true_state: Optional[SignalState]
    selected: SelectorOutput
    frame: Optional[Frame] = None
    vehicles: Optional[list] = None
    tls_states: Optional[dict] = None
    detections: list = field(default_factory=list)
    events: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)


@dataclass
class EpisodeResult:
    scene: str
    seed: int
    agent: str
    perception: str
    summary: dict
    selector: dict
    sim_s: float
    wall_s: float
    records: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)


class ClosedLoop:
    """One closed-loop episode.

    Args:
        scene: the scene.
        hdmap: its map.
        agent: the planner.
        recognizer: the perception (oracle or ViTLR), or ``None`` for no camera at all: nothing is
            rendered and the selector sees no detections (for agents that use the true state,
            or ignore signals, this runs at SUMO speed).
        seed: drives SUMO, rendering, sensor noise and localization.
        conditions: override of the scene's conditions.
        duration_s: episode length after the ego departs [s] (default the scene's).
        renderer: ``auto``, ``egl`` or ``tiny``.
        signal_model: a perception error model (``select(true_state, distance_m, t_s)``) used instead of
            camera + recognizer + selector, e.g. the gym env's noisy oracle.
        render: render camera frames (default: when there is a recognizer).
        keep_frames: keep every rendered frame in the records; otherwise each record's frame is
            handed to ``run``'s progress callback and then dropped.
        pipeline: camera -> NPU timing (:mod:`tlsim.recognition.pipeline`). Default: a recognizer
            with an NPU timing model (ViTLR) gets ``PipelineConfig()`` (capture delay, estimated
            RV1126 latency, busy frames dropped); others (the oracle) answer at once.
    """

    def __init__(self, scene: Scene, hdmap: HDMap, agent, recognizer, seed: int = 0,
                 conditions: Optional[Conditions] = None, duration_s: Optional[float] = None,
                 renderer: str = "auto", keep_frames: bool = False, ego: Optional[EgoRoute] = None,
                 camera: Optional[Camera] = None, signal_model=None, render: Optional[bool] = None,
                 pipeline: Optional[PipelineConfig] = None) -> None:
        self.scene, self.hdmap, self.agent, self.recognizer = scene, hdmap, agent, recognizer
        self.seed = int(seed)
        self.conditions = conditions or scene.spec.conditions
        self.duration_s = duration_s if duration_s is not None else scene.spec.duration_s
        self.renderer_name = renderer
        self.keep_frames = keep_frames
        self.camera = camera or Camera()
        self.ego_spec = ego or scene.spec.ego or auto_ego_route(hdmap, self.seed)
        self.signal_model = signal_model
        self.render = (recognizer is not None) if render is None else bool(render)
        if pipeline is None and callable(getattr(recognizer, "npu_latency_s", None)):
            pipeline = PipelineConfig()
        self.pipeline = NpuPipeline(recognizer, pipeline) if (pipeline is not None and recognizer is not None) else None
        self._last_out: Optional[SelectorOutput] = None
        self._last_dets: list = []
        self._last_stop = None
        self._pending = None
        self.last_frame: Optional[Frame] = None
        self.session: Optional[TrafficSession] = None
        self.renderer: Optional[Renderer] = None
        self.records: list[StepRecord] = []
        self.timings = dict.fromkeys(("traffic", "render", "perception", "selector", "agent", "judge"), 0.0)

    # ------------------------------------------------------------------ lifecycle
    def reset(self) -> None:
        self.close()
        self.session = TrafficSession(self.scene, SessionConfig(seed=self.seed), ego=self.ego_spec).start()
        if self.render:
            try:
                self.renderer = Renderer(self.hdmap, self.conditions, self.scene.spec.occluders, seed=self.seed,
                                         renderer=self.renderer_name, camera=self.camera)
            except BaseException:
                self.close()
                raise
        rng = np.random.default_rng(self.seed + 104729)
        self.localizer = Localizer(self.conditions.localization_noise, rng)
        self.selector = EgoLaneSelector(self.camera, self.localizer.sigma, SelectorConfig())
        self.judge = Judge(self.hdmap)
        self.stats = SelectorStats()
        if self.recognizer is not None:
            self.recognizer.reset()
        if self.pipeline is not None:
            self.pipeline.reset()
        self._last_out, self._last_dets = None, []
        self._last_stop = None  # (NextStop, its path arclength [m]): see governing()
        if self.agent is not None:
            self.agent.reset()
        self.records = []
        self.timings = dict.fromkeys(self.timings, 0.0)
        self.ego: Optional[EgoVehicle] = None
        self.route: list[str] = self.session.ego_route
        self._lane_path = self.hdmap.route_lane_path(self.ego_spec.start_lane, self.route)
        deadline = self.ego_spec.depart_s + 60.0
        while not self.session.ego_present():
            self.session.step()
            if self.session.time_s > deadline:
                raise TrafficError("the ego did not depart within 60 s of its departure time", "choose another ego start lane or time")
        st = self.session.ego_state()
        probe = EgoVehicle(self.hdmap, self._lane_path, 0.0, 0.0, self.ego_spec.dims.length_m, self.ego_spec.dims.width_m)
        front_s = probe.path.project(st.x_m, st.y_m)
        self.ego = EgoVehicle(self.hdmap, self._lane_path, front_s, st.speed_mps,
                              self.ego_spec.dims.length_m, self.ego_spec.dims.width_m)
        self.start_s = front_s
        self.end_t = self.session.time_s + self.duration_s
        self._dt = self.session.step_length_s

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None
        if self.session is not None:
            self.session.close()
            self.session = None

    def __enter__(self) -> "ClosedLoop":
        self.reset()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def done(self) -> bool:
        return (self.session is None or not self.session.running or self.session.time_s >= self.end_t - 1e-9 or self.ego.finished
                or self.session.ego_arrived)

    # ------------------------------------------------------------------ one step
    def governing(self):
        """The stop line that governs the ego now (None if none), from its true position.

        The next stop line on the route ahead, except for the first :data:`PAST_LINE_M` metres
        after the ego's front bumper crossed one: then that line, at a negative distance. A
        planner that brakes for a line it places too far (localization error) ends just past it,
        and must still see it as the line it stops for rather than race on to the next one.
        """
        x, y = self.ego.front_xy
        lane = self.ego.lane_id
        pos, _ = lane_position(self.hdmap.lanes[lane], x, y)
        ahead = self.hdmap.next_stop(lane, pos, self.route)
        s = self.ego.front_s_m
        last = self._last_stop
        if last is not None:
            stop, s_line = last
            if (ahead is None or ahead.lane_id != stop.lane_id) and 0.0 <= s - s_line <= PAST_LINE_M:
                return replace(stop, distance_m=s_line - s)
        if ahead is not None:
            self._last_stop = (ahead, s + ahead.distance_m)
        return ahead

    def observe(self) -> Observation:
        """Advance SUMO one step, render, perceive and select; returns what the planner sees.

        Call :meth:`apply` with the planner's acceleration before the next ``observe``. A SUMO
        failure is raised as :class:`TrafficError`; ``reset()`` recovers.
        """
        return self._guard(self._observe)

    def _guard(self, fn, *args):
        from tlsim.errors import TlsimError
        from tlsim.traffic.session import is_sumo_error

        if self.session is None or not self.session.running:
            raise TrafficError("the simulation is not running", "call reset() to start a new episode")
        try:
            return fn(*args)
        except TlsimError:
            raise
        except Exception as err:
            if is_sumo_error(err):
                raise TrafficError(f"SUMO failed: {str(err).splitlines()[0] if str(err) else type(err).__name__}",
                                   "call reset() to start a new episode") from None
            raise

    def _observe(self) -> Observation:
        s, ego, T = self.session, self.ego, self.timings
        t0 = time.perf_counter()
        s.step()
        t_s = s.time_s
        tls = s.all_tls_states()
        # Reading every vehicle costs more than a SUMO step; only the renderer needs them.
        vehicles = s.vehicles() if self.renderer is not None else []
        leader = s.ego_leader(150.0)
        collided = bool(s.ego_collisions())
        t1 = time.perf_counter()
        stop = self.governing()
        relevant = [h.id for h in stop.heads] if stop is not None else []
        cx, cy = ego.center_xy
        pose = Pose(cx, cy, 0.0, ego.yaw_rad)
        frame, detections = None, []
        if self.renderer is not None:
            self.renderer.sync(vehicles, around_xy=(cx, cy))
            frame = self.renderer.capture(pose, t_s, tls, ego.speed_mps, relevant)
        t2 = time.perf_counter()
        est = self.localizer.estimate(pose, self._dt)
        heads = list(stop.heads) if stop is not None else []
        # Every head the camera could resolve (ground truth reaches 200 m from the camera).
        nearby = self.hdmap.heads_within(cx, cy, 400.0) if heads else []
        if self.pipeline is None:
            if self.recognizer is not None:
                detections = self.recognizer.infer(frame)
            t3 = time.perf_counter()
            if self.signal_model is None or self.recognizer is not None:
                out = self.selector.select(detections, heads, est, t_s, other_heads=nearby)
            else:
                out = None  # the error model below stands in for the selector: nothing to select from
        else:
            # The NPU answers later: the selector works on the frame the result came from (its
            # pose estimate and map heads), at that frame's capture time, so ages include latency.
            self.pipeline.submit(t_s, frame, (est, heads, nearby))
            ready = self.pipeline.poll(t_s)
            t3 = time.perf_counter()
            out, detections = self._last_out, self._last_dets
            for res in ready:
                c_est, c_heads, c_nearby = res.context
                detections = res.detections
                out = self.selector.select(detections, c_heads, c_est, res.t_capture_s, other_heads=c_nearby)
            if out is None:
                out = SelectorOutput(SignalState.UNKNOWN, 0.0, float("inf"), None, None, ())
            elif not ready:
                out = replace(out, age_s=self.selector.arbiter.age_s(t_s), raw_state=None, chosen=None)
            else:
                out = replace(out, age_s=self.selector.arbiter.age_s(t_s))
            self._last_out, self._last_dets = out, detections
        true_state = None
        if stop is not None:
            true_state = SignalState.from_sumo(tls[stop.link.tls_id][stop.link.index])
        if self.signal_model is not None:
            # A perception error model stands in for camera + recognizer + selector.
            out = self.signal_model.select(true_state, None if stop is None else stop.distance_m, t_s)
        if stop is not None and (self.recognizer is not None or self.signal_model is not None) \
                and stop.distance_m <= SELECTOR_RANGE_M:
            # Without perception there is no selector to score; beyond SELECTOR_RANGE_M the heads
            # are too small for any camera, so those frames are not scored either.
            self.stats.update(true_state, out.state)
        t4 = time.perf_counter()
        # The planner's distance to the line comes from localization: the true distance less the
        # longitudinal error of the estimate.
        stop_d = None if stop is None else stop.distance_m - float(self.localizer.last_error[0])
        state = out.state
        conf, age = out.confidence, out.age_s
        if getattr(self.agent, "wants_ground_truth", False):
            state = true_state if true_state is not None else SignalState.UNKNOWN
            conf, age = 1.0, 0.0
        lane = self.hdmap.lanes[ego.lane_id]
        obs = Observation(t_s, ego.speed_mps, ego.accel_mps2, stop_d, state, conf, age,
                          None if leader is None else leader[1], None if leader is None else leader[2], lane.speed_mps)
        for key, dt in (("traffic", t1 - t0), ("render", t2 - t1), ("perception", t3 - t2), ("selector", t4 - t3)):
            T[key] += dt
        self._pending = (t_s, tls, vehicles, leader, collided, stop, true_state, out, frame, detections)
        self.last_frame = frame
        return obs

    def apply(self, accel_mps2: float) -> StepRecord:
        """Move the ego with ``accel_mps2`` [m/s^2], mirror it into SUMO and judge the step."""
        return self._guard(self._apply, accel_mps2)

    def _apply(self, accel_mps2: float) -> StepRecord:
        if self._pending is None:
            raise TrafficError("apply() called before observe()", "call observe() first in every step")
        t_s, tls, vehicles, leader, collided, stop, true_state, out, frame, detections = self._pending
        self._pending = None
        s, ego, T = self.session, self.ego, self.timings
        t5 = time.perf_counter()
        ego.step(accel_mps2, self._dt)
        fx, fy = ego.front_xy
        if not self.done:
            s.move_ego(fx, fy, ego.yaw_rad, ego.speed_mps, lane_id=ego.lane_id)
        sample = JudgeSample(
            t_s=t_s, x_m=fx, y_m=fy, yaw_rad=ego.yaw_rad, speed_mps=ego.speed_mps, accel_mps2=ego.accel_mps2,
            lane_id=ego.lane_id, route=tuple(self.route), tls_states=tls,
            leader_gap_m=None if leader is None else leader[1], leader_speed_mps=None if leader is None else leader[2],
            collision=collided, route_progress_m=max(0.0, ego.front_s_m - self.start_s),
            route_length_m=max(ego.path.length_m - self.start_s, 1.0))
        events = self.judge.update(sample)
        T["judge"] += time.perf_counter() - t5
        rec = StepRecord(t_s, fx, fy, ego.yaw_rad, ego.speed_mps, ego.accel_mps2,
                         None if stop is None else stop.distance_m, true_state, out,
                         frame, vehicles, tls, detections, events)
        self.records.append(rec)
        return rec

    def step(self) -> StepRecord:
        """One full step with the loop's own agent."""
        obs = self.observe()
        t = time.perf_counter()
        accel = checked_action(self.agent.act(obs), getattr(self.agent, "name", "agent"))
        self.timings["agent"] += time.perf_counter() - t
        return self.apply(accel)

    def run(self, progress: Optional[Callable[[StepRecord], None]] = None) -> EpisodeResult:
        """Reset, run to the end, close; returns the result."""
        wall0 = time.perf_counter()
        self.reset()
        try:
            t_start = self.session.time_s
            while not self.done:
                rec = self.step()
                if progress is not None:
                    progress(rec)
                if not self.keep_frames:  # frames are large: the caller streams them (e.g. to video)
                    rec.frame, rec.vehicles = None, None
            sim = self.session.time_s - t_start
        finally:
            self.close()
        wall = time.perf_counter() - wall0
        return EpisodeResult(self.scene.name, self.seed, getattr(self.agent, "name", "agent"),
                             getattr(self.recognizer, "name", "none"), self.judge.summary(), self.stats.summary(),
                             sim, wall, self.records, dict(self.timings))
