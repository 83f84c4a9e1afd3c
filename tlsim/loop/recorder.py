"""What an episode leaves behind: the progress bar, video frames, ``episode.mp4``, ``profile.png``, ``report.json``.

:func:`compose_frame` is the one video-frame composer (camera overlay beside the top-down panel);
``tlsim.run``, the suite and the env's ``render()`` all use it. A :class:`Recorder` is the
progress callable of :meth:`ClosedLoop.run`; callers hook into it (the suite's thumbnail and
evidence) instead of subclassing the loop.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Callable, Optional, Sequence

import cv2
import numpy as np

from tlsim.fsutil import atomic_write_text
from tlsim.judge.margins import episode_margins
from tlsim.loop.closed_loop import ClosedLoop, EpisodeResult, StepRecord
from tlsim.loop.frames import materialize
from tlsim.loop.names import uses_backend
from tlsim.loop.spec import EpisodeSpec, Outputs
from tlsim.viz.overlay import PANEL_W, VideoWriter, camera_overlay, topdown_panel
from tlsim.viz.profile import plot_profile

#: The camera's frame rate [Hz], the video's too.
FPS = 15.0

#: A step hook: called with each step's record (its frame still attached) and the loop.
StepHook = Callable[[StepRecord, ClosedLoop], None]


def camera_view(rec: StepRecord, image: Optional[np.ndarray] = None) -> np.ndarray:
    """BGR camera frame of ``rec`` (or ``image``) with detections, map crosses and circles, selected vs true state."""
    return camera_overlay(rec.frame.image if image is None else image, rec)


def topdown_view(hdmap, rec: StepRecord, height: int, traffic: bool = True) -> np.ndarray:
    """BGR ego-centred top-down panel of ``rec``; ``traffic=False`` leaves the other vehicles out."""
    return topdown_panel(hdmap, rec, (rec.vehicles or []) if traffic else [], rec.tls_states or {}, height)


def compose_frame(hdmap, rec: StepRecord, image: Optional[np.ndarray] = None) -> np.ndarray:
    """One BGR video frame: the camera view beside the top-down panel.

    With a camera rig, the camera read this step fills the view (its name under the header) and
    the others are small insets in its top-right corner.
    """
    cam = camera_view(rec, image)
    if rec.views and len(rec.views) > 1 and image is None:
        cam = rig_insets(cam, rec)
    return np.hstack([cam, topdown_view(hdmap, rec, cam.shape[0])])


def rig_insets(view: np.ndarray, rec: StepRecord, scale: float = 0.25) -> np.ndarray:
    """``view`` with the other rig cameras' frames as labelled insets, and the read camera named."""
    out = view.copy()
    h, w = out.shape[:2]
    x1, y = w - 4, 26
    for name, frame in rec.views.items():
        if name == rec.camera:
            continue
        img = cv2.cvtColor(materialize(frame).image, cv2.COLOR_RGB2BGR)
        small = cv2.resize(img, (int(w * scale), int(h * scale)), interpolation=cv2.INTER_AREA)
        sh, sw = small.shape[:2]
        out[y : y + sh, x1 - sw : x1] = small
        cv2.rectangle(out, (x1 - sw - 1, y - 1), (x1, y + sh), (200, 200, 200), 1)
        cv2.putText(out, name, (x1 - sw + 3, y + 13), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
        y += sh + 4
    label = f"camera: {rec.camera} (selected by the map)"
    cv2.putText(out, label, (6, 40), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return out


class Recorder:
    """Streams an episode's frames to its outputs while the loop runs.

    Args:
        loop: the loop it records.
        outputs: what to write, and where (``outputs.folder``; ``None`` writes nothing).
        hooks: step hooks, called after the recorder's own work on each step.
    """

    def __init__(self, loop: ClosedLoop, outputs: Outputs, hooks: Sequence[StepHook] = ()) -> None:
        self.loop, self.outputs, self.hooks = loop, outputs, tuple(hooks)
        self.folder = Path(outputs.folder) if outputs.folder is not None else None
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
        self._video: Optional[VideoWriter] = None
        self._bar = None
        self._t0: Optional[float] = None

    @property
    def video_path(self) -> Optional[Path]:
        """Where ``episode.mp4`` goes, or ``None`` when no video is recorded."""
        if self.folder is None or not self.outputs.video or not self.loop.world.frames:
            return None
        return self.folder / "episode.mp4"

    def __call__(self, rec: StepRecord) -> None:
        if self._t0 is None:
            self._t0 = rec.t_s
            self._open()
        if self._bar is not None:
            self._bar.update(min(round(rec.t_s - self._t0, 1), self._bar.total) - self._bar.n)
        if self._video is not None and rec.frame is not None:
            self._video.write(compose_frame(self.loop.hdmap, rec))
        for hook in self.hooks:
            hook(rec, self.loop)

    def _open(self) -> None:
        if self.outputs.progress_bar:
            # lazy: tqdm only for the interactive CLI's bar
            from tqdm import tqdm

            self._bar = tqdm(
                total=round(self.loop.world.duration_s, 1),
                unit="sim s",
                file=sys.stderr,
                leave=False,
                mininterval=1.0,
                disable=None,
                bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]",
            )
        path = self.video_path
        if path is not None:
            k = self.loop.world.camera.intrinsics
            self._video = VideoWriter(str(path), FPS, (int(k.width_px) + PANEL_W, int(k.height_px)))

    def close(self) -> None:
        """Close the progress bar and finish the video (safe to call twice)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        if self._video is not None:
            self._video.close()
            self._video = None

    def write(self, result: EpisodeResult, report: Optional[dict] = None, title: str = "") -> list[Path]:
        """Write ``profile.png`` and ``report.json`` (as ``outputs`` asks); returns the paths written."""
        written = []
        if self.folder is None:
            return written
        if self.outputs.profile:
            written.append(Path(plot_profile(result.records, str(self.folder / "profile.png"), title)))
        if self.outputs.report and report is not None:
            atomic_write_text(self.folder / "report.json", json.dumps(report, indent=1))
            written.append(self.folder / "report.json")
        if self.video_path is not None and self.video_path.is_file():
            written.append(self.video_path)
        return written


def episode_report(spec: EpisodeSpec, result: EpisodeResult, loop: ClosedLoop) -> dict:
    """``report.json``: the spec's identity, the judge's figures, the selector's, timings and events."""
    s = result.summary
    report = {
        "scene": result.scene,
        "seed": spec.seed,
        "agent": result.agent,
        "perception": spec.perception,
        "backend": spec.backend if uses_backend(spec.perception) else None,
        "conditions": spec.conditions or "scene",
        "score": s["score"],
        "red_violations": s["red_violations"],
        "amber_violations": s["amber_violations"],
        "stopped_correctly": s["stopped_correctly"],
        "false_stops": s["false_stops"],
        "collisions": s["collisions"],
        "hard_brakes": s["hard_brakes"],
        "route_completion": s["route_completion"],
        "selector_accuracy": result.selector["accuracy"],
        "false_go_frames": result.selector["false_go_frames"],
        "green_start_delay_median_s": result.selector["green_start_delay_median_s"],
        "margins": episode_margins(s, result.selector),
        "selector": result.selector,
        "sim_s": round(result.sim_s, 3),
        "wall_s": round(result.wall_s, 3),
        "realtime_factor": round(result.sim_s / max(result.wall_s, 1e-9), 3),
        "timings_s": {k: round(v, 3) for k, v in result.timings.items()},
        "ego_route": list(loop.route),
        "events": s["events"],
    }
    npu = loop.npu_report()
    if npu is not None:
        report["npu"] = npu
    rig = getattr(loop.sensing, "rig_report", None)
    if callable(rig):
        report["rig"] = rig()
    return report


def record(loop: ClosedLoop, spec: EpisodeSpec, hooks: Sequence[StepHook] = (), title: Optional[str] = None):
    """Run ``loop`` to the end while recording ``spec.outputs``; returns ``(result, report)``."""
    recorder = Recorder(loop, spec.outputs, hooks)
    try:
        result = loop.run(recorder)
    finally:
        recorder.close()
    report = episode_report(spec, result, loop)
    if title is None:
        title = f"{result.scene} seed {spec.seed} agent {result.agent} perception {spec.perception}"
    recorder.write(result, report, title)
    return result, report
