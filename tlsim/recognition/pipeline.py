"""The camera -> NPU timing of the recognizer in the closed loop.

A frame captured at time t reaches the NPU at ``t + capture_delay_s`` (exposure, read-out, ISP)
and its result is available at ``start + npu_latency_s``, where ``start`` is the arrival time,
or later when the NPU is still busy with an earlier frame. A frame that arrives while the NPU
is busy is either **dropped** (``policy="drop"``, the default: a real pipeline keeps the newest
frame and the streaming cache never sees the dropped one) or **queued** (``policy="queue"``,
first in, first out). The loop asks :meth:`NpuPipeline.poll` at each step for the results that
have become available; the selector then works on the frame those results came from (its pose
estimate and map heads at capture time), and the state's age includes the latency.

The recognizer's output for a frame is computed when the NPU would start on it (so the model
state matches what the chip would have seen); only its delivery is delayed. A recognizer with
``infer_async(frame)`` (one in a worker process, :mod:`tlsim.loop.workers`) is asked at that
moment and answers in the background; :meth:`NpuPipeline.poll` waits for an answer only when the
timing model delivers it, so a latency of 0 waits within the same step.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass
from typing import Any, Optional

from tlsim.errors import ConfigError

POLICIES = ("drop", "queue")


@dataclass(frozen=True)
class PipelineConfig:
    """Timing of the perception pipeline.

    Attributes:
        capture_delay_s: capture to NPU input [s] (exposure + read-out + ISP).
        npu_latency_s: NPU time per frame [s]; None = the recognizer's NPU timing model estimate
            on ``chip`` (0 for recognizers without one, e.g. the oracle).
        chip: ``rv1126`` or ``rv1126b`` for the estimate.
        policy: ``drop`` or ``queue`` frames that arrive while the NPU is busy.
        max_queue: most frames waiting in ``queue`` mode (the oldest waiting one is dropped beyond it).
    """

    capture_delay_s: float = 0.030
    npu_latency_s: Optional[float] = None
    chip: str = "rv1126"
    policy: str = "drop"
    max_queue: int = 8

    def __post_init__(self) -> None:
        if self.policy not in POLICIES:
            raise ConfigError(f"pipeline policy {self.policy!r} is unknown", f"use one of: {', '.join(POLICIES)}")
        if self.capture_delay_s < 0 or (self.npu_latency_s is not None and self.npu_latency_s < 0):
            raise ConfigError("pipeline delays must be >= 0", "set capture_delay_s and npu_latency_s to seconds >= 0")
        if self.chip not in ("rv1126", "rv1126b"):
            raise ConfigError(f"pipeline chip {self.chip!r} is unknown", "use rv1126 or rv1126b")


@dataclass
class Result:
    """Detections of one frame and when they exist: captured at ``t_capture_s``, ready at ``t_ready_s``."""

    t_capture_s: float
    t_ready_s: float
    detections: list
    context: Any


class NpuPipeline:
    """Delays and drops recognizer results as the camera -> NPU pipeline would.

    Args:
        recognizer: the recognizer (``infer(frame)``).
        config: the timing.
    """

    def __init__(self, recognizer, config: PipelineConfig = PipelineConfig()) -> None:
        self.recognizer, self.config = recognizer, config
        latency = config.npu_latency_s
        if latency is None:
            estimate = getattr(recognizer, "npu_latency_s", None)
            latency = float(estimate(config.chip)) if callable(estimate) else 0.0
        self.latency_s = float(latency)
        self.reset()

    def reset(self) -> None:
        self._busy_until = -float("inf")
        self._waiting: collections.deque = collections.deque()
        self._in_flight: collections.deque = collections.deque()
        self.dropped = 0
        self.processed = 0
        self.busy_s = 0.0  # NPU time charged for the processed frames [s]

    def _start(self, t_arrive: float, frame, context) -> None:
        start = max(t_arrive, self._busy_until)
        latency = self._frame_latency_s(frame)
        self.busy_s += latency
        self._busy_until = start + latency
        infer_async = getattr(self.recognizer, "infer_async", None)
        dets = infer_async(frame) if infer_async is not None else self.recognizer.infer(frame)
        self.processed += 1
        self._in_flight.append(Result(t_arrive - self.config.capture_delay_s, self._busy_until, dets, context))

    def _frame_latency_s(self, frame) -> float:
        """This frame's NPU time [s]: the recognizer may charge a frame more (a camera switch runs
        the full multi-frame pass, :meth:`~tlsim.loop.rig_sensing.RigRecognizer.frame_latency_s`),
        unless the configuration fixes the latency."""
        charge = getattr(self.recognizer, "frame_latency_s", None)
        if self.config.npu_latency_s is not None or charge is None:
            return self.latency_s
        own = charge(frame, self.config.chip)
        return self.latency_s if own is None else float(own)

    def submit(self, t_capture_s: float, frame, context=None) -> None:
        """A frame captured at ``t_capture_s`` [s], with what the selector needs of that moment."""
        arrive = t_capture_s + self.config.capture_delay_s
        self._drain(arrive)
        if arrive >= self._busy_until:
            self._start(arrive, frame, context)
        elif self.config.policy == "drop":
            self.dropped += 1
        else:
            self._waiting.append((arrive, frame, context))
            while len(self._waiting) > self.config.max_queue:
                self._waiting.popleft()
                self.dropped += 1

    def _drain(self, t_s: float) -> None:
        # Queued frames start as soon as the NPU frees up.
        while self._waiting and self._busy_until <= t_s:
            arrive, frame, context = self._waiting.popleft()
            self._start(arrive, frame, context)

    def poll(self, t_s: float) -> list[Result]:
        """Results that became available by ``t_s`` [s], oldest first."""
        self._drain(t_s)
        out = []
        while self._in_flight and self._in_flight[0].t_ready_s <= t_s + 1e-9:
            res = self._in_flight.popleft()
            if hasattr(res.detections, "result"):  # an answer still on its way from a worker
                res.detections = res.detections.result()
            out.append(res)
        return out
