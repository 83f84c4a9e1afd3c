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
"""

from __future__ import annotations

import collections
import time
from typing import Optional

from tlsim.loop.frames import materialize
from tlsim.loop.sensing import CameraSensing, Moment, Sensed
from tlsim.recognition.pipeline import PipelineConfig
from tlsim.render.rig import Rig
from tlsim.selector.camera_select import CameraSelectConfig, CameraSelector


class RigRecognizer:
    """One recognizer stream per rig camera; frames are routed by ``frame.camera``.

    Args:
        base: the recognizer (``infer(frame)``, ``reset()``); with ``for_camera()`` each camera
            gets a stream of its own, with ``history_frames`` and ``prime(frames)`` a switch
            primes it with the camera's last frames.
        rig: the cameras.

    Counts since the last ``reset``: ``switches``, ``frames_recognized``, ``recognize_busy_s`` [s].
    """

    def __init__(self, base, rig: Rig) -> None:
        fork = getattr(base, "for_camera", None)
        self.base, self.rig = base, rig
        self.streams = {c.name: (fork() if callable(fork) else base) for c in rig.cameras}
        depth = int(getattr(base, "history_frames", 0) or 0)
        self._history = {c.name: collections.deque(maxlen=max(depth, 1)) for c in rig.cameras}
        self._depth = depth
        self.reset()

    def reset(self) -> None:
        for rec in {id(r): r for r in self.streams.values()}.values():
            rec.reset()
        for h in self._history.values():
            h.clear()
        self.current: Optional[str] = None
        self.switches = 0
        self.frames_recognized, self.recognize_busy_s = 0, 0.0

    def remember(self, frame) -> None:
        """Keep ``frame`` as its camera's latest (call after the step's inference)."""
        if self._depth:
            self._history[frame.camera].append(frame)

    def is_switch(self, frame) -> bool:
        return self.current is not None and frame.camera != self.current

    def infer(self, frame) -> list:
        frame = materialize(frame)
        t0 = time.perf_counter()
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
        dets = rec.infer(frame)
        self.frames_recognized += 1
        self.recognize_busy_s += time.perf_counter() - t0
        return dets

    def npu_latency_s(self, chip: str = "rv1126") -> float:
        """The base recognizer's streaming NPU latency [s] (0 without a timing model)."""
        est = getattr(self.base, "npu_latency_s", None)
        return float(est(chip)) if callable(est) else 0.0

    def frame_latency_s(self, frame, chip: str = "rv1126") -> Optional[float]:
        """NPU time [s] of a frame that switches camera: the full multi-frame pass; else ``None`` (streaming)."""
        est = getattr(self.base, "npu_latency_s", None)
        if not self.is_switch(frame) or not callable(est):
            return None
        try:
            return float(est(chip, streaming=False))
        except TypeError:  # a timing model without a full-pass figure
            return None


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
        return {
            "cameras": list(self.rig.names),
            "frames_by_camera": dict(self.frames_by_camera),
            "switches": self.chooser.switches,
        }
