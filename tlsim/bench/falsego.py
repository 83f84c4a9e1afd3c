"""False goes over many unscripted episodes: ``python -m tlsim.bench falsego``.

Runs the stop_line agent on ``--seeds`` (episode ``s`` on scene ``scenes[s % len(scenes)]``, the
scene's own ego route and conditions, as ``python -m tlsim.run --scene SCENE --seed s`` does) for
each ``--models`` ViTLR model, and reports per model: red violations, false-go frames and episodes
(:mod:`tlsim.selector.falsego`), the green-start delays, and every false-go event with its
distance, condition, head and cause.

Each finished episode is written to ``OUT/MODEL/episodes/SCENE_SEED.json`` (atomically), with
the arbiter's inputs frame by frame (``trace``), so an interrupted sweep resumes where it stopped
and :mod:`tlsim.selector.replay` can re-run other arbiter settings on the same readings.
``OUT/summary.json`` holds the totals.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np

from tlsim.errors import ConfigError
from tlsim.fsutil import atomic_write_text

DEFAULT_SCENES = ("cross4", "tjunction", "corridor")


def parse_seeds(text: str) -> list[int]:
    """``"0-49"`` or ``"1,5,7"`` or ``"0-9,20"`` -> a sorted list of seeds."""
    seeds: set[int] = set()
    try:
        for part in (p.strip() for p in text.split(",") if p.strip()):
            lo, _, hi = part.partition("-")
            a, b = int(lo), int(hi) if hi else int(lo)
            if b < a:
                raise ValueError(part)
            seeds.update(range(a, b + 1))
    except ValueError:
        raise ConfigError(f"--seeds {text!r} is not a list of seeds", "pass e.g. 0-49 or 1,5,7") from None
    if not seeds:
        raise ConfigError(f"--seeds {text!r} names no seed", "pass e.g. 0-49")
    return sorted(seeds)


def episode_path(out: Path, model: str, scene: str, seed: int) -> Path:
    return out / model / "episodes" / f"{scene}_{seed}.json"


def sweep(
    out: Path,
    models: Sequence[str],
    seeds: Sequence[int],
    scenes: Sequence[str] = DEFAULT_SCENES,
    backend: str = "int8",
    duration_s: float = 45.0,
    progress: Optional[Callable[[str], None]] = None,
) -> dict:
    """Run (or resume) the sweep and return its summary (also written to ``out/summary.json``)."""
    from tlsim.loop import EpisodeSpec, Resources, build, episode_report  # lazy: loads SUMO, torch

    say = progress or (lambda line: None)
    with Resources() as res:
        for model in models:
            for seed in seeds:
                scene = scenes[seed % len(scenes)]
                path = episode_path(out, model, scene, seed)
                if path.is_file():
                    continue
                spec = EpisodeSpec(
                    scene=scene, agent="stop_line", perception=model, backend=backend, seed=seed, duration_s=duration_s
                )
                t0 = time.perf_counter()
                loop = build(spec, resources=res)
                loop.reset()
                trace: list = []
                loop.selector.arbiter.trace = trace
                result = loop.run()
                report = episode_report(spec, result, loop)
                report["trace"] = _truth_trace(result.records)
                report["arbiter_inputs"] = trace
                atomic_write_text(path, json.dumps(report))
                say(
                    f"falsego {model} {scene} seed {seed}: red {report['red_violations']}, "
                    f"false-go frames {report['false_go_frames']}, selector {report['selector_accuracy']}, "
                    f"{time.perf_counter() - t0:.0f} s"
                )
    summary = summarize(out, models, seeds, scenes)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=1) + "\n")
    return summary


def _truth_trace(records) -> list:
    """``[t_s, true state, shown state, stop distance]`` per step (states as names, None without a line)."""
    rows = []
    for r in records:
        rows.append(
            [
                round(r.t_s, 3),
                None if r.true_state is None else r.true_state.name,
                r.selected.state.name,
                None if r.stop_distance_m is None else round(r.stop_distance_m, 2),
            ]
        )
    return rows


def load_episodes(out: Path, model: str, seeds: Sequence[int], scenes: Sequence[str]) -> list[dict]:
    """The episode reports of one model that the sweep has written."""
    reps = []
    for seed in seeds:
        path = episode_path(out, model, scenes[seed % len(scenes)], seed)
        if path.is_file():
            reps.append(json.loads(path.read_text()))
    return reps


DISTANCE_BINS = ((0, 20), (20, 50), (50, 100), (100, 1e9))


def summarize(out: Path, models: Sequence[str], seeds: Sequence[int], scenes: Sequence[str]) -> dict:
    """Totals per model: reds, false goes (frames, episodes, by cause, distance bin, scene, condition), delays."""
    result = {"scenes": list(scenes), "seeds": [min(seeds), max(seeds)], "models": {}}
    for model in models:
        reps = load_episodes(out, model, seeds, scenes)
        delays = [d for r in reps for d in r["selector"]["green_start_delays_s"]]
        causes: dict = {}
        bins = {f"{a}-{b if b < 1e9 else 'inf'}": 0 for a, b in DISTANCE_BINS}
        by_scene: dict = {}
        events = []
        for r in reps:
            sc = by_scene.setdefault(r["scene"], {"episodes": 0, "false_go_frames": 0, "red_violations": 0})
            sc["episodes"] += 1
            sc["false_go_frames"] += r["false_go_frames"]
            sc["red_violations"] += r["red_violations"]
            for ev in r["selector"]["false_go_events"]:
                for c, n in ev["causes"].items():
                    causes[c] = causes.get(c, 0) + n
                d = ev["distance_min_m"]
                for a, b in DISTANCE_BINS:
                    if d is not None and a <= d < b:
                        bins[f"{a}-{b if b < 1e9 else 'inf'}"] += ev["frames"]
                events.append({"scene": r["scene"], "seed": r["seed"], "conditions": r["conditions"], **ev})
        result["models"][model] = {
            "episodes": len(reps),
            "red_violations": sum(r["red_violations"] for r in reps),
            "red_violation_episodes": [f"{r['scene']}:{r['seed']}" for r in reps if r["red_violations"]],
            "false_go_frames": sum(r["false_go_frames"] for r in reps),
            "false_go_episodes": sum(1 for r in reps if r["false_go_frames"]),
            "strict_false_go_frames": sum(r["selector"]["strict_false_go_frames"] for r in reps),
            "false_go_frames_by_cause": causes,
            "false_go_frames_by_distance_m": bins,
            "by_scene": by_scene,
            "green_onsets": sum(r["selector"]["green_onsets"] for r in reps),
            "green_onsets_missed": sum(r["selector"]["green_onsets_missed"] for r in reps),
            "green_start_delay_median_s": round(float(np.median(delays)), 3) if delays else None,
            "green_start_delay_p90_s": round(float(np.percentile(delays, 90)), 3) if delays else None,
            "selector_accuracy_mean": _mean([r["selector_accuracy"] for r in reps]),
            "false_go_events": events,
        }
    return result


def _mean(values) -> Optional[float]:
    vals = [v for v in values if v is not None]
    return round(float(np.mean(vals)), 4) if vals else None


def summary_lines(summary: dict) -> list[str]:
    lines = []
    for model, m in summary["models"].items():
        lines.append(
            f"{model}: {m['episodes']} episodes, red violations {m['red_violations']}, false-go frames "
            f"{m['false_go_frames']} in {m['false_go_episodes']} episodes (strict {m['strict_false_go_frames']}), "
            f"causes {m['false_go_frames_by_cause']}, green-start delay median {m['green_start_delay_median_s']} s "
            f"over {m['green_onsets']} onsets ({m['green_onsets_missed']} missed)"
        )
    return lines
