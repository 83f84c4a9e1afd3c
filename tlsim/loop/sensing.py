"""How the loop senses the ego-lane signal: one small interface, one implementation per way.

Each step the loop hands the sensing a :class:`Moment` (the frame if one was rendered, the true
state, the estimated pose, the governing heads) and gets back a :class:`Sensed` (the selector's
output and the detections behind it). The implementations:

* :class:`CameraSensing`: a recognizer on the camera frame (optionally delayed by the camera ->
  NPU timing pipeline), then the HD-map ego-lane selector.
* :class:`ErrorModelSensing`: a perception-error model (the fitted noisy model, or the truth) in
  place of camera, recognizer and selector.
* :class:`NoSensing`: no perception at all; the selector runs on no detections.

The loop calls :meth:`Sensing.sense` and nothing else: no flags, no tuples.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Optional, Protocol

import numpy as np

from tlsim.hdmap.model import NextStop
from tlsim.loop.frames import FrameLike, materialize
from tlsim.recognition.pipeline import NpuPipeline, PipelineConfig
from tlsim.render.camera import Pose
from tlsim.selector import EgoLaneSelector, SelectorOutput
from tlsim.signals import SignalState

#: Salt of the error model's random stream: its draws follow the episode seed, apart from the others.
ERROR_MODEL_SALT = 104723


@dataclass(frozen=True)
class Moment:
    """What the loop knows of one step, for sensing.

    Attributes:
        t_s: simulation time [s] (the frame's capture time).
        frame: the rendered camera frame (a :class:`~tlsim.loop.frames.PendingFrame` while a render
            worker draws it), or ``None`` when nothing is rendered.
        stop: the governing stop line (its heads as the selector's map has them), or ``None``.
        true_state: the governing signal's true state, or ``None`` without a stop line ahead.
        est_pose: the localization estimate of the ego pose.
        heads: the heads that govern the ego's stop line, as the map has them.
        nearby: every mapped head within 400 m (detections nearer to other heads are not taken).
        views: with a camera rig, every camera's frame by name (``frame`` is the first camera's).
    """

    t_s: float
    frame: Optional[FrameLike]
    stop: Optional[NextStop]
    true_state: Optional[SignalState]
    est_pose: Pose
    heads: list
    nearby: list
    views: Optional[dict] = None


@dataclass(frozen=True)
class Sensed:
    """The perceived ego-lane signal of one step.

    Attributes:
        output: the selector's output (state, confidence, age...).
        detections: the detections it was chosen from (empty without a camera).
        recognize_s: wall time spent in the recognizer [s] (the rest of sensing counts as selection).
        camera: the rig camera whose frame the output was read from (``None``: the one camera).
    """

    output: SelectorOutput
    detections: list = field(default_factory=list)
    recognize_s: float = 0.0
    camera: Optional[str] = None


class Sensing(Protocol):
    """One way to sense the ego-lane signal.

    Attributes:
        name: the perception's name in reports.
        needs_frames: the loop must render camera frames for it.
        scored: its output is scored against the truth (selector accuracy).
    """

    name: str
    needs_frames: bool
    scored: bool

    def reset(self, seed: int, selector: EgoLaneSelector) -> None:
        """Start an episode: ``seed`` is the episode seed, ``selector`` the episode's selector."""
        ...

    def sense(self, moment: Moment) -> Sensed:
        """The perceived ego-lane signal at ``moment``."""
        ...


class CameraSensing:
    """A recognizer on the camera frame, then the HD-map selector.

    Args:
        recognizer: frame in, detections out (:class:`tlsim.recognition.Recognizer`).
        pipeline: camera -> NPU timing (:mod:`tlsim.recognition.pipeline`), or ``None`` for
            results within the same step. A result that the pipeline releases later is selected
            with the pose estimate and map heads of the frame it came from, at that frame's
            capture time, so the signal's age includes the latency.
        name: the perception's name in reports.
    """

    needs_frames = True
    scored = True

    def __init__(self, recognizer, pipeline: Optional[PipelineConfig] = None, name: str = "camera") -> None:
        if getattr(recognizer, "infer_async", None) is None:
            recognizer = _InProcess(recognizer)
        self.recognizer, self.name = recognizer, name
        self.pipeline = NpuPipeline(recognizer, pipeline) if pipeline is not None else None
        self.selector: Optional[EgoLaneSelector] = None
        self._last_out: Optional[SelectorOutput] = None
        self._last_dets: list = []
        self._last_camera: Optional[str] = None

    def reset(self, seed: int, selector: EgoLaneSelector) -> None:
        self.selector = selector
        self.recognizer.reset()
        if self.pipeline is not None:
            self.pipeline.reset()
        self._last_out, self._last_dets, self._last_camera = None, [], None

    def sense(self, m: Moment) -> Sensed:
        return self._sense(m, m.frame, None, None)

    def _sense(self, m: Moment, frame, camera, camera_name: Optional[str]) -> Sensed:
        """Recognise ``frame`` (taken by ``camera``, ``None``: the selector's) and select."""
        t0 = time.perf_counter()
        if self.pipeline is None:
            detections = self.recognizer.infer(frame)
            t1 = time.perf_counter()
            out = self.selector.select(detections, m.heads, m.est_pose, m.t_s, other_heads=m.nearby, camera=camera)
            return Sensed(out, detections, t1 - t0, camera_name)
        self.pipeline.submit(m.t_s, frame, (m.est_pose, m.heads, m.nearby, camera, camera_name))
        ready = self.pipeline.poll(m.t_s)
        t1 = time.perf_counter()
        out, detections, name = self._last_out, self._last_dets, self._last_camera
        for res in ready:
            est, heads, nearby, cam, name = res.context
            detections = res.detections
            out = self.selector.select(detections, heads, est, res.t_capture_s, other_heads=nearby, camera=cam)
        out = self._aged(out, bool(ready), m.t_s)
        self._last_out, self._last_dets, self._last_camera = out, detections, name
        return Sensed(out, detections, t1 - t0, name)

    def _aged(self, out: Optional[SelectorOutput], fresh: bool, t_s: float) -> SelectorOutput:
        """The output to report at ``t_s`` [s]: ``out`` aged to now; without a ``fresh`` reading
        this step the held state ages and has no raw reading."""
        age = self.selector.arbiter.age_s(t_s)
        if out is None:
            return SelectorOutput(SignalState.UNKNOWN, 0.0, float("inf"), None, None, ())
        if not fresh:
            return replace(out, age_s=age, raw_state=None, chosen=None)
        return replace(out, age_s=age)

    def npu_report(self) -> Optional[dict]:
        """The pipeline's timing and frame counts, or ``None`` without a pipeline."""
        p = self.pipeline
        if p is None:
            return None
        return {
            "chip": p.config.chip,
            "policy": p.config.policy,
            "latency_s": round(p.latency_s, 4),
            "capture_delay_s": p.config.capture_delay_s,
            "frames_processed": p.processed,
            "frames_dropped": p.dropped,
        }


class _InProcess:
    """A recognizer in this process: it is handed plain frames (a render worker's arrive pending).

    It counts its inference calls and their wall time since the last ``reset``, as
    :class:`~tlsim.loop.workers.RemoteRecognizer` does: ``frames_recognized``, ``recognize_busy_s`` [s].
    """

    def __init__(self, inner) -> None:
        self.inner = inner
        self.frames_recognized, self.recognize_busy_s = 0, 0.0

    def __getattr__(self, name: str):
        return getattr(self.inner, name)

    def reset(self) -> None:
        self.frames_recognized, self.recognize_busy_s = 0, 0.0
        self.inner.reset()

    def infer(self, frame) -> list:
        frame = materialize(frame)
        t0 = time.perf_counter()
        dets = self.inner.infer(frame)
        self.frames_recognized += 1
        self.recognize_busy_s += time.perf_counter() - t0
        return dets


class ErrorModelSensing:
    """A perception-error model in place of camera, recognizer and selector.

    Args:
        model: ``reset(rng)`` and ``select(true_state, distance_m, t_s) -> SelectorOutput``, e.g.
            :class:`~tlsim.recognition.noise_model.NoisyOracle` or :class:`~tlsim.recognition.noise_model.TrueState`.
        name: the perception's name in reports.
    """

    needs_frames = False
    scored = True

    def __init__(self, model, name: str) -> None:
        self.model, self.name = model, name

    def reset(self, seed: int, selector: EgoLaneSelector) -> None:
        # One seed drives all the noise: the model's draws follow the episode seed.
        self.model.reset(np.random.default_rng([int(seed), ERROR_MODEL_SALT]))

    def sense(self, m: Moment) -> Sensed:
        distance = None if m.stop is None else m.stop.distance_m
        return Sensed(self.model.select(m.true_state, distance, m.t_s))


class NoSensing:
    """No perception: the selector runs on no detections (so it outputs UNKNOWN), unscored."""

    name = "none"
    needs_frames = False
    scored = False

    def reset(self, seed: int, selector: EgoLaneSelector) -> None:
        self.selector = selector

    def sense(self, m: Moment) -> Sensed:
        return Sensed(self.selector.select([], m.heads, m.est_pose, m.t_s, other_heads=m.nearby))
