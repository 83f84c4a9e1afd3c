"""The episode's home: one way to describe, build, run and record a closed-loop episode.

* :class:`EpisodeSpec` (:mod:`tlsim.loop.spec`): everything that defines an episode, frozen and validated.
* :func:`build` (:mod:`tlsim.loop.build`): spec -> scene, map, route, conditions, agent, recognizer -> loop.
* :class:`ClosedLoop` (:mod:`tlsim.loop.closed_loop`): steps the episode; public read-outs.
* :mod:`tlsim.loop.sensing`: camera, error-model or no sensing of the ego-lane signal.
* :mod:`tlsim.loop.recorder`: progress bar, video, ``profile.png``, ``report.json``.
* :mod:`tlsim.loop.names`: the perception and backend vocabulary, with the old names' aliases.

Example::

    from tlsim.loop import EpisodeSpec, build
    spec = EpisodeSpec(scene="cross4", agent="stop_line", perception="vitlr3", backend="onnx", seed=0, duration_s=30.0)
    result = build(spec).run()
    print(result.summary["score"], result.summary["red_violations"])
"""

from tlsim.loop.build import ExternalAgent, Resources, build
from tlsim.loop.closed_loop import PAST_LINE_M, SELECTOR_RANGE_M, ClosedLoop, EpisodeResult, StepRecord
from tlsim.loop.recorder import Recorder, compose_frame, episode_report, record
from tlsim.loop.spec import EgoOverride, EpisodeSpec, NpuSettings, Outputs

__all__ = [
    "PAST_LINE_M",
    "SELECTOR_RANGE_M",
    "ClosedLoop",
    "EgoOverride",
    "EpisodeResult",
    "EpisodeSpec",
    "ExternalAgent",
    "NpuSettings",
    "Outputs",
    "Recorder",
    "Resources",
    "StepRecord",
    "build",
    "compose_frame",
    "episode_report",
    "record",
]
