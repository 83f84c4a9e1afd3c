"""Turn a case into an episode spec, and keep the evidence its checks need while it runs.

Everything here runs inside one worker process (libsumo allows one simulation per process).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from tlsim.errors import SceneError
from tlsim.loop import ClosedLoop, EpisodeSpec, Outputs, StepRecord
from tlsim.loop.names import is_plugin
from tlsim.loop.recorder import camera_view, topdown_view
from tlsim.suite.case import Case

#: The thumbnail shows the approach with the stop line this far ahead [m].
THUMB_AT_M = 35.0
#: Governing heads count as occluded within this distance of the line [m].
OCCLUSION_RANGE_M = 100.0


def scene_ref(case: Case) -> str:
    """The case's scene as :func:`tlsim.loop.build` takes it (paths made relative to the case file)."""
    text = case.spec.scene
    if text.startswith(("game:", "netgenerate:")):
        return text
    if "/" in text or text.endswith((".yaml", ".sumocfg", ".xml")):
        return str(case.resolve(text))
    return text


def spec_from_case(case: Case, folder: str, video: bool = False) -> EpisodeSpec:
    """The episode of ``case``; its artifacts go to ``folder``.

    Raises:
        SceneError: an extra route file the case names does not exist.
    """
    s = case.spec
    # load_case has already turned old perception names into current ones.
    perception = str(case.resolve(s.perception)) if is_plugin(s.perception) else s.perception
    # Files the case names are relative to the case file, wherever the suite runs from.
    agent = str(case.resolve(s.agent)) if s.agent.endswith(".py") else s.agent
    extra = []
    for rel in s.extra_routes:
        path = case.resolve(rel)
        if not path.is_file():
            raise SceneError(
                f"{case.path}: extra_routes file {path} does not exist", "fix the path (relative to the case file)"
            )
        extra.append(str(path))
    return EpisodeSpec(
        scene=scene_ref(case),
        agent=agent,
        agent_args=s.agent_args,
        perception=perception,
        perception_args=s.perception_args,
        backend=s.backend,
        conditions=s.conditions.preset,
        localization_noise=s.conditions.localization_noise,
        condition_tweaks=s.conditions.tweaks(),
        seed=s.seed,
        duration_s=s.duration_s,
        removed_signals=s.map.remove_signals,
        ego=s.ego,
        occluders=s.occluders,
        extra_routes=tuple(extra),
        cameras=s.cameras,
        camera_mode=s.camera_mode,
        leader=s.leader,
        traffic_scale=s.traffic_scale,
        outputs=Outputs(folder=folder, report=False, video=video, profile=True),
    )


@dataclass
class Evidence:
    """What the suite's checks need beyond the step records (frames are dropped after each step).

    It is a step hook of the recorder: call it with each record and the loop.
    """

    hdmap: object
    thumbnail: Optional[np.ndarray] = None
    occluded_frames: int = 0
    min_visibility: Optional[float] = None
    frames: int = 0
    flickered_dark: int = 0
    extra: dict = field(default_factory=dict)

    def __call__(self, rec: StepRecord, loop: ClosedLoop) -> None:
        near = rec.stop_distance_m is not None and rec.stop_distance_m <= THUMB_AT_M
        if rec.frame is None:
            if self.thumbnail is None and near:
                self.thumbnail = topdown_view(self.hdmap, rec, 384, traffic=False)
            return
        self.frames += 1
        governing = {h.id for h in (loop.first_stop.heads if loop.first_stop else ())}
        if rec.stop_distance_m is not None and rec.stop_distance_m <= OCCLUSION_RANGE_M:
            vis = [light.visibility for light in rec.frame.lights if light.head_id in governing]
            if vis:
                self.min_visibility = min(vis) if self.min_visibility is None else min(self.min_visibility, min(vis))
                self.occluded_frames += int(min(vis) < 0.5)
        self.flickered_dark += sum(light.flickered_dark for light in rec.frame.lights)
        if self.thumbnail is None and near:
            self.thumbnail = camera_view(rec)

    def finish(self, records: list) -> None:
        """Without a thumbnail from the approach, the top-down view of the last step."""
        if self.thumbnail is None and records:
            self.thumbnail = topdown_view(self.hdmap, records[-1], 384, traffic=False)
