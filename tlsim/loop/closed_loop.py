"""The closed loop, one step at a time: traffic -> render -> sense -> plan -> act -> judge.

:class:`ClosedLoop` owns one SUMO session and one frame source: a renderer in this process, or a
render worker (and a recognition worker) that overlap with it (:mod:`tlsim.loop.workers`). Each
camera step (1/15 s, SUMO's 0.067 s):

1. SUMO advances; the ego's pose set at the previous step is already in it, so traffic reacts.
2. Vehicles are mirrored into pybullet and the ego camera frame is rendered with ground truth
   (only when the sensing or the caller needs frames).
3. The localizer perturbs the true pose.
4. The sensing (:mod:`tlsim.loop.sensing`) turns the moment into the perceived ego-lane state:
   recognizer + HD-map selector on the frame, an error model, or nothing.
5. The agent sees an :class:`~tlsim.planning.Observation` and returns an acceleration.
6. The ego (highway-env kinematics) integrates it and is mirrored into SUMO.
7. The judge scores the step from ground truth; the selector's accuracy is counted.

Build a loop with :func:`tlsim.loop.build`; this module only steps it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Callable, Optional

import numpy as np

from tlsim.ego.localization import Localizer
from tlsim.ego.vehicle import EgoVehicle
from tlsim.errors import TlsimError, TrafficError
from tlsim.hdmap.map import HDMap, lane_position
from tlsim.hdmap.model import NextStop
from tlsim.judge import Judge, JudgeSample
from tlsim.loop.frames import LocalFrames, PendingFrame, materialize
from tlsim.loop.records import EpisodeResult, StepRecord
from tlsim.loop.sensing import Moment, Sensing
from tlsim.loop.workers import WorkerError
from tlsim.planning.interface import Observation, checked_action
from tlsim.render.camera import Camera, Pose
from tlsim.render.multicam import RigRenderer
from tlsim.render.renderer import Frame, Renderer
from tlsim.render.rig import Rig, wide_rig
from tlsim.scenes.loader import Scene
from tlsim.scenes.schema import Conditions, EgoRoute
from tlsim.selector import EgoLaneSelector, SelectorConfig, SelectorOutput, SelectorStats
from tlsim.selector.falsego import false_go_cause, is_false_go
from tlsim.signals import SignalState
from tlsim.traffic.leader import LeaderSpec
from tlsim.traffic.session import SessionConfig, TrafficSession, is_sumo_error

#: The selector's accuracy is scored on frames with the stop line at most this far ahead [m].
SELECTOR_RANGE_M = 120.0
#: After its front bumper crosses a stop line, the ego is still governed by it for this long [m]
#: (a negative stop distance), so a stop just past the line is a stop for that line.
PAST_LINE_M = 3.0
#: Every head within this radius of the ego [m] is a candidate for the selector's "other heads"
#: (ground truth reaches 200 m from the camera).
NEARBY_HEADS_M = 400.0
#: Salt of the localizer's random stream.
LOCALIZER_SALT = 104729
STAGES = ("traffic", "render", "perception", "selector", "agent", "judge")


@dataclass(frozen=True)
class EpisodeWorld:
    """Everything an episode is built from, resolved (see :func:`tlsim.loop.build`).

    Attributes:
        scene: the scene, with any occluders and routes a case added.
        hdmap: its map.
        ego: the ego route.
        conditions: the sensing conditions.
        seed: drives SUMO, rendering, sensor noise and localization.
        duration_s: episode length after the ego departs [s].
        renderer: ``auto``, ``egl`` or ``tiny``.
        camera: the ego camera model (shared by the ground truth and the selector); with a rig,
            its first camera's.
        rig: the cameras (two or more: each renders every step and the HD map picks one).
        frames: render camera frames.
        removed_signals: traffic lights whose heads the selector's map lacks (the world still
            shows them and the judge still scores them).
        leader: a scripted vehicle ahead of the ego (:mod:`tlsim.traffic.leader`), or ``None``.
    """

    scene: Scene
    hdmap: HDMap
    ego: EgoRoute
    conditions: Conditions
    seed: int
    duration_s: float
    renderer: str = "auto"
    camera: Camera = field(default_factory=Camera)
    rig: Rig = field(default_factory=wide_rig)
    frames: bool = False
    removed_signals: frozenset = frozenset()
    leader: Optional[LeaderSpec] = None


@dataclass
class _Pending:
    """What :meth:`ClosedLoop.observe` leaves for :meth:`ClosedLoop.apply`."""

    t_s: float
    tls: dict
    vehicles: list
    leader: Optional[tuple]
    collided: bool
    stop: Optional[NextStop]
    true_state: Optional[SignalState]
    out: SelectorOutput
    frame: Optional[Frame]
    detections: list
    loc_error: np.ndarray
    camera: Optional[str] = None
    views: Optional[dict] = None


class ClosedLoop:
    """One closed-loop episode (build it with :func:`tlsim.loop.build`).

    Args:
        world: the resolved scene, map, ego route, conditions and seed.
        agent: the planner (``reset()``, ``act(obs) -> acceleration [m/s^2]``); a caller that
            feeds the actions itself (the env) uses :meth:`observe` / :meth:`apply` instead of
            :meth:`step`.
        sensing: how the ego-lane signal is perceived (:mod:`tlsim.loop.sensing`).
        keep_frames: keep every rendered frame in the records; otherwise each record's frame is
            handed to ``run``'s progress callback and then dropped.
        workers: a :class:`~tlsim.loop.workers.WorkerPool` that renders (and recognises) in
            worker processes, overlapping with this one; ``None`` renders here, one stage after
            the other. The result is the same either way.
        owned: closed with the loop (the workers :func:`~tlsim.loop.build` started for it alone).

    Public read-outs: :attr:`time_s`, :attr:`elapsed_s`, :attr:`progress_m`, :attr:`arrived`,
    :attr:`done`, :attr:`route`, :attr:`first_stop`, :meth:`governing`, :attr:`last_frame`,
    :meth:`judge_summary`, :meth:`npu_report`, :attr:`records`, :attr:`timings`.
    """

    def __init__(
        self, world: EpisodeWorld, agent, sensing: Sensing, keep_frames: bool = False, workers=None, owned=None
    ) -> None:
        self.world, self.agent, self.sensing = world, agent, sensing
        self.workers, self._owned = workers, owned
        self.hdmap = world.hdmap
        self.seed = world.seed
        self.keep_frames = keep_frames
        self.session: Optional[TrafficSession] = None
        self.frames = None  # the episode's frame source (tlsim.loop.frames)
        self.ego: Optional[EgoVehicle] = None
        self._last_frame = None
        self.first_stop: Optional[NextStop] = None
        self.route: list[str] = []
        self.records: list[StepRecord] = []
        self.timings = dict.fromkeys(STAGES, 0.0)
        self._pending: Optional[_Pending] = None
        self._last_stop = None
        self._fresh = False

    # ------------------------------------------------------------------ lifecycle
    def reset(self) -> None:
        """Start (or restart) the episode: SUMO, the renderer, the ego at its departure."""
        w = self.world
        self._end_episode()
        if self.workers is not None and self.workers.broken:
            raise WorkerError(
                "this loop's worker processes were shut down (by close(), or a worker died)",
                "build a new loop, or pass resources=Resources() to build() to keep workers across episodes",
            )
        self.session = TrafficSession(w.scene, SessionConfig(seed=w.seed), ego=w.ego, leader=w.leader).start()
        if w.frames:
            try:
                self.frames = self.workers.frames(w) if self.workers is not None else LocalFrames(self._renderer())
            except BaseException:
                self._end_episode()
                raise
        self.localizer = Localizer(w.conditions.localization_noise, np.random.default_rng(w.seed + LOCALIZER_SALT))
        programs = {gid: g.transitions for gid, g in w.hdmap.groups.items() if g.transitions}
        yellows = {gid: g.yellow_s for gid, g in w.hdmap.groups.items() if g.yellow_s}
        self.selector = EgoLaneSelector(w.camera, self.localizer.sigma, SelectorConfig(), programs, yellows)
        self.judge = Judge(w.hdmap)
        self.stats = SelectorStats()
        self.sensing.reset(w.seed, self.selector)
        self._last_stop = None  # (NextStop, its path arclength [m]): see governing()
        if self.agent is not None:
            self.agent.reset()
        self.records = []
        self.timings = dict.fromkeys(STAGES, 0.0)
        self._pending = None
        self._last_frame = None
        self._fresh = True  # run() right after reset() need not start SUMO again
        self.route = self.session.ego_route
        self._place_ego()
        self.first_stop = self.governing()

    def _place_ego(self) -> None:
        """Step SUMO until the ego departs, then take it over at SUMO's position and speed."""
        w, s = self.world, self.session
        deadline = w.ego.depart_s + 60.0
        while not s.ego_present():
            s.step()
            if s.time_s > deadline:
                raise TrafficError(
                    "the ego did not depart within 60 s of its departure time", "choose another ego start lane or time"
                )
        st = s.ego_state()
        lane_path = self.hdmap.route_lane_path(w.ego.start_lane, self.route)
        dims = w.ego.dims
        probe = EgoVehicle(self.hdmap, lane_path, 0.0, 0.0, dims.length_m, dims.width_m)
        front_s = probe.path.project(st.x_m, st.y_m)
        self.ego = EgoVehicle(self.hdmap, lane_path, front_s, st.speed_mps, dims.length_m, dims.width_m)
        self.start_s = front_s
        self.start_t = s.time_s
        self.end_t = s.time_s + w.duration_s
        self._dt = s.step_length_s

    def _renderer(self):
        w = self.world
        if len(w.rig) > 1:
            return RigRenderer(
                w.hdmap, w.conditions, w.scene.spec.occluders, rig=w.rig, seed=w.seed, renderer=w.renderer
            )
        return Renderer(
            w.hdmap, w.conditions, w.scene.spec.occluders, seed=w.seed, renderer=w.renderer, camera=w.camera
        )

    def _end_episode(self) -> None:
        frames, self.frames = self.frames, None
        try:
            if frames is not None:
                frames.close()
        finally:
            if self.session is not None:
                self.session.close()
                self.session = None

    def close(self) -> None:
        """End the episode; workers started for this loop alone stop too (safe to call twice)."""
        try:
            self._end_episode()
        finally:
            if self._owned is not None:
                self._owned.close()

    def __enter__(self) -> "ClosedLoop":
        self.reset()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ read-outs
    @property
    def time_s(self) -> float:
        """SUMO's simulation time [s]."""
        return self.session.time_s

    @property
    def elapsed_s(self) -> float:
        """Simulation time since the ego departed [s]."""
        return self.session.time_s - self.start_t

    @property
    def progress_m(self) -> float:
        """Metres the ego's front bumper has driven along its route since it departed."""
        return max(0.0, self.ego.front_s_m - self.start_s)

    @property
    def arrived(self) -> bool:
        """The ego reached the end of its route."""
        return bool(self.ego.finished or self.session.ego_arrived)

    @property
    def closed(self) -> bool:
        """No simulation is open (before ``reset()``, after ``close()`` or a failure)."""
        return self.session is None

    @property
    def done(self) -> bool:
        """The episode is over: time is up, the ego arrived, or SUMO stopped."""
        return (
            self.session is None
            or not self.session.running
            or self.session.time_s >= self.end_t - 1e-9
            or self.ego.finished
            or self.session.ego_arrived
        )

    @property
    def last_frame(self) -> Optional[Frame]:
        """The latest camera frame (``None`` before the first or without rendering); waits for a render worker."""
        frame = self._last_frame
        if isinstance(frame, PendingFrame):
            frame = self._last_frame = frame.result()
        return frame

    def judge_summary(self) -> dict:
        """The judge's running summary: score, counts, route completion, events."""
        return self.judge.summary()

    def npu_report(self) -> Optional[dict]:
        """The camera -> NPU pipeline's timing and frame counts, or ``None`` without one."""
        report = getattr(self.sensing, "npu_report", None)
        return report() if callable(report) else None

    def governing(self) -> Optional[NextStop]:
        """The stop line that governs the ego now (None if none), from its true position.

        The next stop line on the route ahead, except for the first :data:`PAST_LINE_M` metres
        after the ego's front bumper crossed one: then that line, at a negative distance. A
        planner that brakes for a line it places too far (localization error) ends just past it,
        and must still see it as the line it stops for rather than race on to the next one.
        The heads of a removed signal are missing (the selector's map lacks them).
        """
        stop = self._governing_line()
        if stop is not None and stop.link.tls_id in self.world.removed_signals:
            stop = replace(stop, heads=())
        return stop

    def _governing_line(self) -> Optional[NextStop]:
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

    # ------------------------------------------------------------------ one step
    def observe(self) -> Observation:
        """Advance SUMO one step, render and sense; returns what the planner sees.

        Call :meth:`apply` with the planner's acceleration before the next ``observe``. A SUMO
        failure is raised as :class:`TrafficError`; ``reset()`` recovers.
        """
        return self._guard(self._observe)

    def _guard(self, fn, *args):
        if self.session is None or not self.session.running:
            raise TrafficError("the simulation is not running", "call reset() to start a new episode")
        try:
            return fn(*args)
        except TlsimError:
            raise
        except Exception as err:
            if is_sumo_error(err):
                raise TrafficError(
                    f"SUMO failed: {str(err).splitlines()[0] if str(err) else type(err).__name__}",
                    "call reset() to start a new episode",
                ) from None
            raise

    def _observe(self) -> Observation:
        self._fresh = False
        s, ego, T = self.session, self.ego, self.timings
        t0 = time.perf_counter()
        s.step()
        t_s = s.time_s
        tls = s.all_tls_states()
        # Reading every vehicle costs more than a SUMO step; only the renderer needs them.
        vehicles = s.vehicles() if self.frames is not None else []
        leader = s.ego_leader(150.0)
        collided = bool(s.ego_collisions())
        t1 = time.perf_counter()
        stop = self.governing()
        cx, cy = ego.center_xy
        pose = Pose(cx, cy, 0.0, ego.yaw_rad)
        frame = views = None
        if self.frames is not None:
            relevant = [h.id for h in stop.heads] if stop is not None else []
            frame = self.frames.capture(vehicles, (cx, cy), pose, t_s, tls, ego.speed_mps, relevant)
            if isinstance(frame, dict):  # a rig: every camera's frame
                views, frame = frame, next(iter(frame.values()))
        t2 = time.perf_counter()
        est = self.localizer.estimate(pose, self._dt)
        heads = list(stop.heads) if stop is not None else []
        nearby = self.hdmap.heads_within(cx, cy, NEARBY_HEADS_M) if heads else []
        true_state = None if stop is None else SignalState.from_sumo(tls[stop.link.tls_id][stop.link.index])
        sensed = self.sensing.sense(Moment(t_s, frame, stop, true_state, est, heads, nearby, views))
        if views is not None and sensed.camera is not None:
            frame = views[sensed.camera]  # the record and the video show the camera read
        out = sensed.output
        if stop is not None and self.sensing.scored and stop.distance_m <= SELECTOR_RANGE_M:
            # Beyond SELECTOR_RANGE_M the heads are too small for any camera: not scored.
            cause = None
            if is_false_go(true_state, out.state):
                camera = self.world.rig[sensed.camera].camera if sensed.camera else self.world.camera
                cause = false_go_cause(out, camera, pose, heads, nearby)
            self.stats.update(true_state, out.state, t_s, stop.distance_m, cause, stop.lane_id)
        elif self.sensing.scored:
            self.stats.gap(t_s, true_state)
        if stop is not None and self.sensing.scored:
            # The distance bins reach past SELECTOR_RANGE_M (to 200 m, binned apart): how far out it is right.
            self.stats.update_distance(true_state, out.state, stop.distance_m)
        t3 = time.perf_counter()
        obs = self._observation(t_s, stop, true_state, out, leader)
        T["traffic"] += t1 - t0
        T["render"] += t2 - t1
        T["perception"] += sensed.recognize_s
        T["selector"] += (t3 - t2) - sensed.recognize_s
        self._pending = _Pending(
            t_s,
            tls,
            vehicles,
            leader,
            collided,
            stop,
            true_state,
            out,
            frame,
            sensed.detections,
            np.array(self.localizer.last_error, dtype=float),
            sensed.camera if views is not None else None,
            views,
        )
        self._last_frame = frame
        return obs

    def _observation(self, t_s, stop, true_state, out: SelectorOutput, leader) -> Observation:
        ego = self.ego
        # The planner's distance to the line comes from localization: the true distance less the
        # longitudinal error of the estimate.
        stop_d = None if stop is None else stop.distance_m - float(self.localizer.last_error[0])
        state, conf, age = out.state, out.confidence, out.age_s
        if getattr(self.agent, "wants_ground_truth", False):
            state = true_state if true_state is not None else SignalState.UNKNOWN
            conf, age = 1.0, 0.0
        lane = self.hdmap.lanes[ego.lane_id]
        return Observation(
            t_s,
            ego.speed_mps,
            ego.accel_mps2,
            stop_d,
            state,
            conf,
            age,
            None if leader is None else leader[1],
            None if leader is None else leader[2],
            lane.speed_mps,
            None if stop is None else self.hdmap.groups[stop.link.group_id].yellow_s,
        )

    def apply(self, accel_mps2: float) -> StepRecord:
        """Move the ego with ``accel_mps2`` [m/s^2], mirror it into SUMO and judge the step.

        Without ``keep_frames`` only the newest record keeps its frame, views and vehicles: a
        caller stepping the loop (the env) reads them from the step's own record, and an episode
        would otherwise hold every frame (0.7 MB each, about 1 MB a step with the rest).
        """
        rec = self._guard(self._apply, accel_mps2)
        rec.frame = materialize(rec.frame)
        if not self.keep_frames and len(self.records) > 1:
            prev = self.records[-2]
            prev.frame, prev.views, prev.vehicles = None, None, None
        return rec

    def _apply(self, accel_mps2: float) -> StepRecord:
        p = self._pending
        if p is None:
            raise TrafficError("apply() called before observe()", "call observe() first in every step")
        self._pending = None
        s, ego = self.session, self.ego
        t5 = time.perf_counter()
        ego.step(accel_mps2, self._dt)
        fx, fy = ego.front_xy
        if not self.done:
            s.move_ego(fx, fy, ego.yaw_rad, ego.speed_mps, lane_id=ego.lane_id)
        leader = p.leader
        sample = JudgeSample(
            t_s=p.t_s,
            x_m=fx,
            y_m=fy,
            yaw_rad=ego.yaw_rad,
            speed_mps=ego.speed_mps,
            accel_mps2=ego.accel_mps2,
            lane_id=ego.lane_id,
            route=tuple(self.route),
            tls_states=p.tls,
            leader_gap_m=None if leader is None else leader[1],
            leader_speed_mps=None if leader is None else leader[2],
            collision=p.collided,
            route_progress_m=max(0.0, ego.front_s_m - self.start_s),
            route_length_m=max(ego.path.length_m - self.start_s, 1.0),
        )
        events = self.judge.update(sample)
        self.timings["judge"] += time.perf_counter() - t5
        rec = StepRecord(
            p.t_s,
            fx,
            fy,
            ego.yaw_rad,
            ego.speed_mps,
            ego.accel_mps2,
            None if p.stop is None else p.stop.distance_m,
            p.true_state,
            p.out,
            p.frame,
            p.vehicles,
            p.tls,
            p.detections,
            events,
            loc_error=p.loc_error,
            camera=p.camera,
            views=p.views,
        )
        self.records.append(rec)
        return rec

    def step(self) -> StepRecord:
        """One full step with the loop's own agent."""
        rec = self._step()
        rec.frame = materialize(rec.frame)
        return rec

    def _step(self) -> StepRecord:
        # The record's frame may still be pending in a render worker.
        obs = self.observe()
        t = time.perf_counter()
        accel = checked_action(self.agent.act(obs), getattr(self.agent, "name", "agent"))
        self.timings["agent"] += time.perf_counter() - t
        return self._guard(self._apply, accel)

    def _deliver(self, rec: StepRecord, progress) -> None:
        rec.frame = materialize(rec.frame)
        if progress is not None:
            progress(rec)
        if not self.keep_frames:  # frames are large: the caller streams them (e.g. to video)
            rec.frame, rec.vehicles, rec.views = None, None, None

    def run(self, progress: Optional[Callable[[StepRecord], None]] = None) -> EpisodeResult:
        """Reset (unless just reset), run to the end, close; returns the result.

        Args:
            progress: called with each step's record while its frame is still attached (a
                :class:`~tlsim.loop.recorder.Recorder` is such a callable).
        """
        wall0 = time.perf_counter()
        if not (self.session is not None and self._fresh):
            self.reset()
        try:
            t_start = self.session.time_s
            held = None
            while not self.done:
                rec = self._step()
                if held is not None:
                    self._deliver(held, progress)
                # A frame a worker is still drawing is delivered after the next step, so the
                # worker draws it while SUMO steps; the records reach ``progress`` in order.
                held = rec if isinstance(rec.frame, PendingFrame) else None
                if held is None:
                    self._deliver(rec, progress)
            if held is not None:
                self._deliver(held, progress)
            sim = self.session.time_s - t_start
        except KeyboardInterrupt:
            # It may have struck inside a worker message; a half-read socket would hang the drain.
            if self.workers is not None:
                self.workers.abandon()
            raise
        finally:
            self.close()
        wall = time.perf_counter() - wall0
        return EpisodeResult(
            self.world.scene.name,
            self.seed,
            getattr(self.agent, "name", "agent"),
            self.sensing.name,
            self.judge.summary(),
            self.stats.summary(),
            sim,
            wall,
            self.records,
            dict(self.timings),
        )
