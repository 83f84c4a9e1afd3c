"""Run one case in this process and return its result as plain data (the unit a backend ships).

The result holds only deterministic values, except ``wall_s``: the same case and seed give the
same result on any backend (:func:`comparable` drops ``wall_s``). Artifacts go to
``OUT/cases/NAME/``: ``thumb.png``, ``profile.png``, and for a failing case ``episode.mp4``.
"""

from __future__ import annotations

import time
from pathlib import Path

from tlsim.errors import TlsimError
from tlsim.suite.case import METRICS, Case, check_expectation, load_case

#: Status values of a result.
PASS, FAIL, SKIPPED, ERROR = "pass", "fail", "skipped", "error"
THUMB_W, THUMB_H = 320, 192


def case_dir(out: Path, name: str) -> Path:
    return Path(out) / "cases" / name


def comparable(result: dict) -> dict:
    """The result less its timing: what must be identical across backends and reruns."""
    return {k: v for k, v in result.items() if k not in ("wall_s",)}


def run_case_file(case_path: str, out: str, video_on_failure: bool = True) -> dict:
    """Backend entry point: load the case at ``case_path`` and run it (see :func:`run_case`)."""
    return run_case(load_case(case_path), Path(out), video_on_failure)


def run_case(case: Case, out: Path, video_on_failure: bool = True) -> dict:
    """Run ``case``; never raises for a case's own problem (that is an ``error`` result)."""
    t0 = time.perf_counter()
    spec = case.spec
    base = {"name": spec.name, "digest": case.digest, "file": str(case.path.name), "scene": spec.scene,
            "seed": spec.seed, "agent": spec.agent, "perception": spec.perception,
            "backend": spec.backend if spec.perception not in ("oracle", "none") else None,
            "group": spec.group, "tags": list(spec.tags), "fast": spec.fast, "description": spec.description,
            "expect": dict(spec.expect)}
    try:
        recognizer = _recognizer(spec)
    except TlsimError as err:
        if "no trained weights" in str(err):
            return {**base, "status": SKIPPED, "reasons": [f"model not available: {err.problem}"], "wall_s": 0.0}
        return {**base, "status": ERROR, "reasons": [str(err)], "wall_s": round(time.perf_counter() - t0, 3)}
    try:
        result = _episode(case, out, recognizer, video=False)
        if result["status"] == FAIL and video_on_failure and recognizer is not None:
            # Same seed, same episode: the rerun only adds the video a person needs to see the failure.
            result = _episode(case, out, _recognizer(spec), video=True)
    except TlsimError as err:
        return {**base, "status": ERROR, "reasons": [str(err)], "wall_s": round(time.perf_counter() - t0, 3)}
    return {**base, **result, "wall_s": round(time.perf_counter() - t0, 3)}


def _recognizer(spec):
    from tlsim.recognition.factory import make_recognizer

    return make_recognizer(spec.perception, spec.backend)


def _episode(case: Case, out: Path, recognizer, video: bool) -> dict:
    import cv2
    import numpy as np

    from tlsim.fsutil import atomic_write_bytes
    from tlsim.hdmap.map import HDMap
    from tlsim.planning import load_agent
    from tlsim.suite import checks
    from tlsim.suite.scenario import Evidence, SuiteLoop, conditions, ego_route, resolve_scene
    from tlsim.viz.overlay import PANEL_W, VideoWriter, camera_overlay, topdown_panel
    from tlsim.viz.profile import plot_profile

    spec = case.spec
    scene = resolve_scene(case)
    hdmap = HDMap.from_scene(scene)
    ego = ego_route(case, scene, hdmap)
    cond = conditions(case, scene, hdmap, ego)
    agent = load_agent(spec.agent, **spec.agent_args)
    loop = SuiteLoop(scene, hdmap, agent, recognizer, seed=spec.seed, conditions=cond, duration_s=spec.duration_s,
                     ego=ego, removed_signals=spec.map.remove_signals)
    folder = case_dir(out, spec.name)
    folder.mkdir(parents=True, exist_ok=True)
    ev = Evidence()
    writer = VideoWriter(str(folder / "episode.mp4"), 15.0, (640 + PANEL_W, 384)) if video else None
    thumb_at = 35.0  # the thumbnail shows the approach with the stop line this far ahead [m]

    def progress(rec):
        if rec.frame is None:
            if ev.thumbnail is None and rec.stop_distance_m is not None and rec.stop_distance_m <= thumb_at:
                ev.thumbnail = topdown_panel(hdmap, rec, [], rec.tls_states, 384)
            return
        ev.frames += 1
        governing = {h.id for h in (loop.first_stop.heads if loop.first_stop else ())}
        if rec.stop_distance_m is not None and rec.stop_distance_m <= 100.0:
            vis = [l.visibility for l in rec.frame.lights if l.head_id in governing]
            if vis:
                ev.min_visibility = min(vis) if ev.min_visibility is None else min(ev.min_visibility, min(vis))
                ev.occluded_frames += int(min(vis) < 0.5)
        ev.flickered_dark += sum(l.flickered_dark for l in rec.frame.lights)
        need_thumb = ev.thumbnail is None and rec.stop_distance_m is not None and rec.stop_distance_m <= thumb_at
        if writer is not None or need_thumb:
            cam = camera_overlay(rec.frame.image, rec)
            if need_thumb:
                ev.thumbnail = cam
            if writer is not None:
                writer.write(np.hstack([cam, topdown_panel(hdmap, rec, rec.vehicles, rec.tls_states, cam.shape[0])]))

    try:
        result = loop.run(progress)
    finally:
        if writer is not None:
            writer.close()
    s = result.summary
    metrics = {k: s[k] for k in METRICS}
    metrics["score"] = round(float(metrics["score"]), 6)
    metrics["route_completion"] = round(float(metrics["route_completion"]), 6)
    acc = result.selector.get("accuracy")
    metrics["selector_accuracy"] = None if acc is None else round(float(acc), 6)
    exercised = checks.evaluate(spec, result.records, s["events"], hdmap, loop.first_stop, loop.loc_errors, ev)
    reasons = [f"expected {k} {v}, got {metrics[k]}" for k, v in spec.expect.items() if not check_expectation(metrics[k], v)]
    reasons += [f"scenario does not exercise {k}: {c['detail']}" for k, c in exercised.items() if not c["ok"]]
    if ev.thumbnail is None and result.records:
        ev.thumbnail = topdown_panel(hdmap, result.records[-1], [], result.records[-1].tls_states, 384)
    artifacts = {}
    if ev.thumbnail is not None:
        h, w = ev.thumbnail.shape[:2]
        size = (THUMB_W, THUMB_H) if w > 400 else (int(w * THUMB_H / h), THUMB_H)  # camera frame, or the top-down panel
        ok, png = cv2.imencode(".png", cv2.resize(ev.thumbnail, size, interpolation=cv2.INTER_AREA))
        atomic_write_bytes(folder / "thumb.png", png.tobytes())
        artifacts["thumbnail"] = f"cases/{spec.name}/thumb.png"
    plot_profile(result.records, str(folder / "profile.png"), f"{spec.name}: {scene.name} seed {spec.seed} {spec.agent}/{spec.perception}")
    artifacts["profile"] = f"cases/{spec.name}/profile.png"
    if video:
        artifacts["video"] = f"cases/{spec.name}/episode.mp4"
    events = [{k: (round(v, 3) if isinstance(v, float) else v) for k, v in e.items() if k != "detail"} | {"detail": e["detail"]}
              for e in s["events"]]
    return {"status": "fail" if reasons else "pass", "reasons": reasons, "metrics": metrics, "checks": exercised,
            "events": events, "ego_route": list(loop.route), "sim_s": round(result.sim_s, 3), "artifacts": artifacts}
