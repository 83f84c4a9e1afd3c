"""Run one case in this process and return its result as plain data (the unit a backend ships).

The result holds only deterministic values, except ``wall_s``: the same case and seed give the
same result on any backend (:func:`comparable` drops ``wall_s``). Artifacts go to
``OUT/cases/NAME/``: ``thumb.png``, ``profile.png``, and for a failing case ``episode.mp4``.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Optional

import cv2
import numpy as np

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_bytes
from tlsim.judge.margins import episode_margins
from tlsim.loop import EpisodeSpec, Resources, build, record
from tlsim.loop.names import uses_backend, uses_camera
from tlsim.suite import checks, planner
from tlsim.suite.case import METRICS, Case, check_expectation, load_case
from tlsim.suite.scenario import Evidence, spec_from_case

#: Status values of a result.
PASS, FAIL, SKIPPED, ERROR = "pass", "fail", "skipped", "error"
THUMB_W, THUMB_H = 320, 192


_RESOURCES: dict = {}


def resources() -> Resources:
    """This process's scenes, maps, recognizers and loop workers, kept from case to case.

    A suite worker runs many cases: the recognizer (the RKNN build takes a minute) and the loop's
    worker processes are started once, and each episode resets them, which gives the same
    result as starting afresh.
    """
    if "res" not in _RESOURCES:
        _RESOURCES["res"] = Resources()
    return _RESOURCES["res"]


def case_dir(out: Path, name: str) -> Path:
    return Path(out) / "cases" / name


def comparable(result: dict) -> dict:
    """The result less its timing: what must be identical across backends and reruns."""
    return {k: v for k, v in result.items() if k not in ("wall_s",)}


def run_case_file(
    case_path: str, out: str, video_on_failure: bool = True, pipeline: str = "auto", agent: Optional[str] = None
) -> dict:
    """Backend entry point: load the case at ``case_path`` and run it (see :func:`run_case`)."""
    return run_case(load_case(case_path), Path(out), video_on_failure, pipeline, agent)


def run_case(
    case: Case, out: Path, video_on_failure: bool = True, pipeline: str = "auto", agent=None, agent_object=None
) -> dict:
    """Run ``case``; never raises for a case's own problem (that is an ``error`` result).

    Args:
        pipeline: the loop's :attr:`~tlsim.loop.EpisodeSpec.pipeline` (the same result either way).
        agent: an agent file to drive instead of the case's agent (the planner test kit,
            :mod:`tlsim.suite.planner`): the case then passes on no red violation and no collision,
            and its own expectations and checks become ``notes``.
        agent_object: an agent instance to drive, in the same way (:mod:`tlsim.testing`).
    """
    t0 = time.perf_counter()
    reference_expect = None
    if agent is not None or agent_object is not None:
        reference_expect = dict(case.spec.expect)
        case = planner.with_agent(case, agent_object if agent_object is not None else Path(agent))
    spec = case.spec
    base = {
        "name": spec.name,
        "digest": case.digest,
        "file": str(case.path.name),
        "scene": spec.scene,
        "seed": spec.seed,
        "agent": spec.agent,
        "perception": spec.perception,
        "backend": None,
        "group": spec.group,
        "tags": list(spec.tags),
        "fast": spec.fast,
        "description": spec.description,
        "expect": dict(spec.expect),
    }
    if reference_expect is not None:
        base["agent"] = Path(spec.agent).name
        base["reference_expect"] = reference_expect
    folder = case_dir(out, spec.name)
    try:
        episode = replace(spec_from_case(case, str(folder)), pipeline=pipeline)
        base["perception"] = episode.perception
        base["backend"] = episode.backend if uses_backend(episode.perception) else None
        result = _episode(case, episode, agent_object, reference_expect)
        if result["status"] == FAIL and video_on_failure and uses_camera(episode.perception) and agent_object is None:
            # Same seed, same episode: the rerun only adds the video a person needs to see the failure.
            video = replace(episode, outputs=replace(episode.outputs, video=True))
            result = _episode(case, video, None, reference_expect)
    except TlsimError as err:
        if "no trained weights" in str(err):
            return {**base, "status": SKIPPED, "reasons": [f"model not available: {err.problem}"], "wall_s": 0.0}
        return {**base, "status": ERROR, "reasons": [str(err)], "wall_s": round(time.perf_counter() - t0, 3)}
    return {**base, **result, "wall_s": round(time.perf_counter() - t0, 3)}


def _episode(case: Case, episode: EpisodeSpec, agent_object=None, reference_expect: Optional[dict] = None) -> dict:
    spec = case.spec
    loop = build(episode, agent=agent_object, resources=resources())
    ev = Evidence(loop.hdmap)
    title = f"{spec.name}: {loop.world.scene.name} seed {spec.seed} {spec.agent}/{episode.perception}"
    result, _ = record(loop, episode, hooks=[ev], title=title)
    ev.finish(result.records)
    s = result.summary
    metrics = {k: (s[k] if k in s else result.selector.get(k, 0)) for k in METRICS}
    metrics["score"] = round(float(metrics["score"]), 6)
    metrics["route_completion"] = round(float(metrics["route_completion"]), 6)
    acc = result.selector.get("accuracy")
    metrics["selector_accuracy"] = None if acc is None else round(float(acc), 6)
    metrics["green_start_delay_median_s"] = result.selector.get("green_start_delay_median_s")
    metrics["selector_accuracy_by_distance"] = accuracy_by_distance(result.selector)
    metrics["margins"] = episode_margins(s, result.selector)
    loc_errors = [r.loc_error for r in result.records]
    exercised = checks.evaluate(spec, result.records, s["events"], loop.hdmap, loop.first_stop, loc_errors, ev)
    reasons = [
        f"expected {k} {v}, got {metrics[k]}" for k, v in spec.expect.items() if not check_expectation(metrics[k], v)
    ]
    notes = []
    if reference_expect is None:
        reasons += [f"scenario does not exercise {k}: {c['detail']}" for k, c in exercised.items() if not c["ok"]]
    else:
        notes = planner.planner_notes(reference_expect, metrics, exercised)
    artifacts = {}
    if ev.thumbnail is not None:
        _write_thumbnail(ev.thumbnail, Path(episode.outputs.folder) / "thumb.png")
        artifacts["thumbnail"] = f"cases/{spec.name}/thumb.png"
    artifacts["profile"] = f"cases/{spec.name}/profile.png"
    if episode.outputs.video:
        artifacts["video"] = f"cases/{spec.name}/episode.mp4"
    events = [
        {k: (round(v, 3) if isinstance(v, float) else v) for k, v in e.items() if k != "detail"}
        | {"detail": e["detail"]}
        for e in s["events"]
    ]
    return {
        "status": "fail" if reasons else "pass",
        "reasons": reasons,
        **({"notes": notes} if reference_expect is not None else {}),
        "metrics": metrics,
        "checks": exercised,
        "events": events,
        "ego_route": list(loop.route),
        "sim_s": round(result.sim_s, 3),
        "artifacts": artifacts,
    }


def accuracy_by_distance(selector: dict) -> dict:
    """``{"0-50": accuracy or None, ...}``: the selector's accuracy per distance bin to the stop line
    (:data:`~tlsim.selector.stats.DISTANCE_BINS_M`); reported, not expectable (a bin may be empty)."""
    return {label: b["accuracy"] for label, b in selector.get("by_distance", {}).items()}


def _write_thumbnail(image: np.ndarray, path: Path) -> None:
    h, w = image.shape[:2]
    size = (THUMB_W, THUMB_H) if w > 400 else (int(w * THUMB_H / h), THUMB_H)  # camera frame, or the top-down panel
    ok, png = cv2.imencode(".png", cv2.resize(image, size, interpolation=cv2.INTER_AREA))
    atomic_write_bytes(path, png.tobytes())
