"""The camera rig against the wide camera alone, on the same episodes: ``python -m tlsim.bench rig``.

Runs ViTLR (``--model``, INT8 by default) with the stop_line agent on each ``--scenes`` x
``--seeds`` episode twice, once per ``--cameras`` value (default ``wide`` and ``rig``), and
reports per scene and camera setting the ego-lane state accuracy by distance to the stop line
(frames pooled over the seeds, :data:`~tlsim.selector.stats.DISTANCE_BIN_LABELS`), red
violations, hard brakes and, for the rig, the frames read from each camera. The departure time
of episode ``s`` is the scene's plus ``s * --depart-step`` seconds, so the seeds meet the signal
in different phases. Each finished episode is written to ``OUT/SETTING/SCENE_SEED.json``
(atomically), so an interrupted run resumes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Optional, Sequence

from tlsim.fsutil import atomic_write_text
from tlsim.selector.stats import DISTANCE_BIN_LABELS

COUNTS = ("frames", "correct", "wrong", "unknown")


def run_rig_bench(
    out: Path,
    scenes: Sequence[str],
    seeds: Sequence[int],
    cameras: Sequence[str] = ("wide", "rig"),
    model: str = "vitlr3",
    backend: str = "int8",
    duration_s: float = 45.0,
    depart_step_s: float = 7.0,
    progress: Optional[Callable[[str], None]] = None,
) -> dict:
    """Run (or resume) the episodes and return the summary (also ``out/summary.json``)."""
    from tlsim.loop import EgoOverride, EpisodeSpec, Resources, build, episode_report  # lazy: SUMO, torch
    from tlsim.scenes import load_scene  # lazy: as above

    say = progress or (lambda line: None)
    with Resources() as res:
        for scene in scenes:
            depart = (load_scene(scene).spec.ego or EgoOverride()).depart_s or 0.0
            for setting in cameras:
                for seed in seeds:
                    path = out / setting / f"{scene}_{seed}.json"
                    if path.is_file():
                        continue
                    spec = EpisodeSpec(
                        scene=scene,
                        perception=model,
                        backend=backend,
                        seed=seed,
                        duration_s=duration_s,
                        cameras=setting,
                        ego=EgoOverride(depart_s=depart + seed * depart_step_s),
                    )
                    loop = build(spec, resources=res)
                    report = episode_report(spec, loop.run(), loop)
                    atomic_write_text(path, json.dumps(report, indent=1) + "\n")
                    acc = report["selector"]["by_distance"]
                    say(
                        f"rig bench {scene} seed {seed} {setting}: red {report['red_violations']}, "
                        + ", ".join(f"{k} m {_fmt(v['accuracy'])}" for k, v in acc.items())
                    )
    summary = summarize(out, scenes, seeds, cameras)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    return summary


def summarize(out: Path, scenes: Sequence[str], seeds: Sequence[int], cameras: Sequence[str]) -> dict:
    """Pool the written episodes: per scene and setting, the counts and accuracy per distance bin."""
    table: dict = {}
    for scene in scenes:
        for setting in cameras:
            bins = {b: dict.fromkeys(COUNTS, 0) for b in DISTANCE_BIN_LABELS}
            row = {"episodes": 0, "red_violations": 0, "hard_brakes": 0, "frames_by_camera": {}}
            for seed in seeds:
                path = out / setting / f"{scene}_{seed}.json"
                if not path.is_file():
                    continue
                rep = json.loads(path.read_text(encoding="utf-8"))
                row["episodes"] += 1
                row["red_violations"] += rep["red_violations"]
                row["hard_brakes"] += rep["hard_brakes"]
                for b, counts in rep["selector"]["by_distance"].items():
                    for k in COUNTS:
                        bins[b][k] += counts[k]
                for cam, n in (rep.get("rig") or {}).get("frames_by_camera", {}).items():
                    row["frames_by_camera"][cam] = row["frames_by_camera"].get(cam, 0) + n
            for counts in bins.values():
                counts["accuracy"] = round(counts["correct"] / counts["frames"], 4) if counts["frames"] else None
            table.setdefault(scene, {})[setting] = {**row, "by_distance": bins}
    return {"seeds": list(seeds), "cameras": list(cameras), "scenes": table}


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.3f}"


def summary_lines(summary: dict) -> list[str]:
    """The accuracy-by-distance table, one line per scene and setting."""
    head = " / ".join(DISTANCE_BIN_LABELS)
    lines = [f"ego-lane state accuracy by distance to the line ({head} m), seeds {summary['seeds']}"]
    for scene, settings in summary["scenes"].items():
        for setting, row in settings.items():
            acc = " / ".join(_fmt(row["by_distance"][b]["accuracy"]) for b in DISTANCE_BIN_LABELS)
            cams = f", frames {row['frames_by_camera']}" if row["frames_by_camera"] else ""
            lines.append(
                f"  {scene:<10} {setting:<6} {acc}   reds {row['red_violations']}, hard brakes "
                f"{row['hard_brakes']}, {row['episodes']} episodes{cams}"
            )
    return lines
