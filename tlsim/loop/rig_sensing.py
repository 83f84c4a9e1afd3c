"""Sensing with a camera rig: the HD map picks the camera each frame, the recognizer reads that one.

:class:`RigSensing` is :class:`~tlsim.loop.sensing.CameraSensing` over a
:class:`~tlsim.render.rig.Rig`. Each step every camera renders (a real rig's cameras all
capture); :class:`~tlsim.selector.camera_select.CameraSelector` picks one from the governing
heads projected with the pose estimate (Apollo's rule, with hysteresis), the recognizer reads
that camera's frame, and the ego-lane selector projects the heads through that camera.

:class:`RigRecognizer` keeps one recognizer stream per camera (ViTLR's frame history and
streaming cache; one backend). A stream reads only its own camera's frames, so a switch to
another camera starts that camera's stream afresh from its last frames: one full multi-frame
pass, which the NPU timing model charges (:meth:`RigRecognizer.frame_latency_s`). A recognizer
without per-camera streams (a user's file) is shared by the cameras and reset at a switch.

Camera mode ``both`` (:class:`BothSensing`) recognises every camera each step instead, each on
its own stream, and keeps one reading per frame by Autoware's fusion rule; the NPU runs all the
streams, and a model too slow for them is refused.
"""

from __future__ import annotations

import collections
import time
from typing import Optional

from tlsim.loop.frames import materialize
from tlsim.loop.sensing import CameraSensing, Moment, Sensed
from tlsim.recognition.pipeline import PipelineConfig
from tlsim.render.rig import Rig
from tlsim.selector.camera_select import CameraSelectConfig, CameraSelector, check_npu_budget, fuse


def camera_streams(base, rig: Rig) -> dict:
    """One recognizer per camera of ``rig``: ``base.for_camera(name)`` where it can fork (a
    stream of its own, or another model for that camera), else ``base`` itself."""
    fork = getattr(base, "for_camera", None)
    return {c.name: (fork(c.name) if callable(fork) else base) for c in rig.cameras}


def stream_models(streams: dict) -> dict:
    """The model folder name each camera's stream reads with (``None`` where it has none)."""
    return {name: getattr(getattr(rec, "model_dir", None), "name", None) for name, rec in streams.items()}


def reset_streams(streams: dict) -> None:
    """Reset each distinct recognizer of ``streams`` once (a shared one is reset once)."""
    for rec in {id(r): r for r in streams.values()}.values():
        rec.reset()


class RigRecognizer:
    """One recognizer stream per rig camera; frames are routed by ``frame.camera``.

    Args:
        base: the recognizer (``infer(frame)``, ``reset()``); with ``for_camera()`` each camera
            gets a stream of its own, with ``history_frames`` and ``prime(frames)`` a switch
            primes it with the camera's last frames.
        rig: the cameras.

    ``switches`` counts the camera changes since the last ``reset`` (the sensing's in-process
    wrapper counts the frames and their wall time).
    """

    def __init__(self, base, rig: Rig) -> None:
        self.base, self.rig = base, rig
        self.streams = camera_streams(base, rig)
        depth = max(int(getattr(r, "history_frames", 0) or 0) for r in [base, *self.streams.values()])
        self._history = {c.name: collections.deque(maxlen=max(depth, 1)) for c in rig.cameras}
        self._depth = depth
        self._streaming_s: dict = {}  # (camera, chip) -> a per-camera model's streaming latency [s]
        self.reset()

    def reset(self) -> None:
        reset_streams(self.streams)
        for h in self._history.values():
            h.clear()
        self.current: Optional[str] = None
        self.switches = 0

    def remember(self, frame) -> None:
        """Keep ``frame`` as its camera's latest (call after the step's inference)."""
        if self._depth:
            self._history[frame.camera].append(frame)

    def is_switch(self, frame) -> bool:
        return self.current is not None and frame.camera != self.current

    def infer(self, frame) -> list:
        frame = materialize(frame)
        rec = self.streams[frame.camera]
        if frame.camera != self.current:
            if self.current is not None:
                self.switches += 1
            rec.reset()
            prime = getattr(rec, "prime", None)
            past = [f for f in self._history[frame.camera] if f.t_s < frame.t_s - 1e-9]
            if callable(prime) and past:
                prime(past)
            self.current = frame.camera
        return rec.infer(frame)

    def npu_latency_s(self, chip: str = "rv1126") -> float:
        """The base recognizer's streaming NPU latency [s] (0 without a timing model)."""
        est = getattr(self.base, "npu_latency_s", None)
        return float(est(chip)) if callable(est) else 0.0

    def frame_latency_s(self, frame, chip: str = "rv1126") -> Optional[float]:
        """NPU time [s] of ``frame`` where it is not the base's streaming figure: a frame that
        switches camera costs that camera model's full multi-frame pass, a frame of a camera with
        a model of its own that model's streaming pass; else ``None`` (the base's streaming figure)."""
        rec = self.streams.get(frame.camera, self.base)
        est = getattr(rec, "npu_latency_s", None)
        if not callable(est):
            return None
        if self.is_switch(frame):
            try:
                return float(est(chip, streaming=False))
            except TypeError:  # a timing model without a full-pass figure
                return None
        if getattr(rec, "model_dir", None) == getattr(self.base, "model_dir", None):
            return None
        key = (frame.camera, chip)
        if key not in self._streaming_s:
            self._streaming_s[key] = float(est(chip))
        return self._streaming_s[key]


class RigSensing(CameraSensing):
    """A recognizer on the camera the HD map picks, then the ego-lane selector (see the module doc).

    Args:
        recognizer: as :class:`CameraSensing`'s (wrapped in a :class:`RigRecognizer`).
        rig: the cameras (two or more).
        pipeline: camera -> NPU timing, or ``None``.
        name: the perception's name in reports.
        select: the camera selection's border and hysteresis.
    """

    def __init__(
        self,
        recognizer,
        rig: Rig,
        pipeline: Optional[PipelineConfig] = None,
        name: str = "camera",
        select: CameraSelectConfig = CameraSelectConfig(),
    ) -> None:
        self.rig = rig
        self.rig_recognizer = RigRecognizer(recognizer, rig)
        self.chooser = CameraSelector(rig, select)
        super().__init__(self.rig_recognizer, pipeline, name)
        self.frames_by_camera: dict = {}

    def reset(self, seed: int, selector) -> None:
        super().reset(seed, selector)
        self.chooser.reset()
        self.frames_by_camera = dict.fromkeys(self.rig.names, 0)

    def sense(self, m: Moment) -> Sensed:
        name = self.chooser.select(m.heads, m.est_pose)
        views = m.views or {}
        sensed = self._sense(m, views[name], self.rig[name].camera, name)
        self.frames_by_camera[name] += 1
        for frame in views.values():
            self.rig_recognizer.remember(materialize(frame))
        return sensed

    def rig_report(self) -> dict:
        """Frames read from each camera and the switches between them, this episode."""
        p = self.pipeline
        fps = p.processed / p.busy_s if p is not None and p.busy_s > 0 else None
        return {
            "cameras": list(self.rig.names),
            "mode": "select",
            "models": stream_models(self.rig_recognizer.streams),
            "frames_by_camera": dict(self.frames_by_camera),
            "switches": self.chooser.switches,
            # the selected stream's NPU rate, its switches' full passes included
            "npu_fps": None if fps is None else round(fps, 1),
        }


class AllCameras:
    """Every camera's frame recognised each step, each on its own stream: the ``both`` mode's
    recognizer. ``infer(views)`` takes the frames by camera name and returns the detections by
    camera name; its NPU time is the streams' one after the other on the one NPU."""

    def __init__(self, base, rig: Rig) -> None:
        self.base, self.rig = base, rig
        self.streams = camera_streams(base, rig)

    def reset(self) -> None:
        reset_streams(self.streams)

    def infer(self, views) -> dict:
        return {name: self.streams[name].infer(materialize(frame)) for name, frame in views.items()}

    def npu_latency_s(self, chip: str = "rv1126") -> float:
        """The streams' streaming NPU latencies [s] summed: one NPU runs them one after another."""
        total = 0.0
        for rec in self.streams.values():
            est = getattr(rec, "npu_latency_s", None)
            total += float(est(chip)) if callable(est) else 0.0
        return total


class BothSensing(CameraSensing):
    """The recognizer on every camera, one reading kept per frame by Autoware's rule (camera mode ``both``).

    Args:
        recognizer: as :class:`CameraSensing`'s, run on every camera's stream.
        rig: the cameras.
        pipeline: camera -> NPU timing, or ``None``; with a timing model, the NPU budget for all the
            streams is checked here (:func:`~tlsim.selector.camera_select.check_npu_budget`).
        name: the perception's name in reports.
        rate_hz: the camera rate [Hz].
    """

    def __init__(self, recognizer, rig: Rig, pipeline=None, name: str = "camera", rate_hz: float = 15.0) -> None:
        self.rig = rig
        self.all = AllCameras(recognizer, rig)
        super().__init__(self.all, pipeline, name)
        self.budget_fps = None
        if self.pipeline is not None and self.pipeline.latency_s > 0:
            per_stream = self.pipeline.latency_s / len(rig)
            self.budget_fps = check_npu_budget(per_stream, len(rig), rate_hz, pipeline.chip, str(name))
        self.frames_by_camera: dict = {}

    def reset(self, seed: int, selector) -> None:
        super().reset(seed, selector)
        self.frames_by_camera = dict.fromkeys(self.rig.names, 0)

    def sense(self, m: Moment) -> Sensed:
        t0 = time.perf_counter()
        views = dict(m.views or {})
        context = (m.est_pose, m.heads, m.nearby)
        if self.pipeline is None:
            results = [(m.t_s, self.all.infer(views), context)]
        else:
            self.pipeline.submit(m.t_s, views, context)
            results = [(r.t_capture_s, r.detections, r.context) for r in self.pipeline.poll(m.t_s)]
        t1 = time.perf_counter()
        out, detections, name = self._last_out, self._last_dets, self._last_camera
        for t_capture, dets, (est, heads, nearby) in results:
            readings = {
                cam: self.selector.read(dets[cam], heads, est, nearby, self.rig[cam].camera) for cam in self.rig.names
            }
            name, reading = fuse(readings)
            detections = dets[name]
            out = self.selector.arbitrate(reading, heads, t_capture)
            self.frames_by_camera[name] += 1
        out = self._aged(out, bool(results), m.t_s)
        self._last_out, self._last_dets, self._last_camera = out, detections, name
        return Sensed(out, detections, t1 - t0, name)

    def rig_report(self) -> dict:
        """Frames whose kept reading came from each camera, and the NPU budget's frame rate."""
        return {
            "cameras": list(self.rig.names),
            "mode": "both",
            "models": stream_models(self.all.streams),
            "frames_by_camera": dict(self.frames_by_camera),
            "switches": None,
            "npu_fps": None if self.budget_fps is None else round(self.budget_fps, 1),
        }
