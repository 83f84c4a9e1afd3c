"""Real-time factor of the full closed loop on cross4, per perception backend, pipelined and sequential.

Each configuration runs the same seeded episode (stop_line agent) twice where frames are
rendered: **pipelined** (render and ViTLR in worker processes, :mod:`tlsim.loop.workers`) and
**sequential** (one process, one stage after the other), in the same run, so their ratio is
measured on the same machine state. Each run reports the real-time factor, the main process's
time split (traffic, render, perception, selector, agent, judge: in the pipelined loop
"perception" and "render" are the main process's waits for the workers), the peak resident
memory of the main process plus its workers, the episode's false-go frames and median
green-start delay (:mod:`tlsim.selector.falsego`), the selector's accuracy by distance to the stop
line (:data:`~tlsim.selector.stats.DISTANCE_BINS_M`), and whether the two reports agree. ``--profile``
adds, per stage, the functions with the most own time (cProfile, sequential loop).

Configurations are named by ``--backends``: ``none``, ``truth``, ``gt-boxes`` (perceptions) and
``onnx``, ``int8``, ``rknn``, ``torch`` (ViTLR-3 on that runtime). A configuration whose model is
not available is reported with the reason instead of a number.
"""

from __future__ import annotations

import cProfile
import json
import pstats
import time
from pathlib import Path
from typing import Optional

from tlsim.errors import ConfigError, TlsimError
from tlsim.loop import EpisodeSpec, Resources, build, episode_report

PERCEPTION_CONFIGS = ("none", "truth", "gt-boxes")
VITLR_BACKENDS = ("onnx", "int8", "rknn", "torch")
DEFAULT_BACKENDS = ("none", "truth", "gt-boxes", "onnx", "int8", "rknn")
_VOLATILE = ("wall_s", "realtime_factor", "timings_s")


def parse_backends(text: str) -> list[str]:
    """``"onnx,int8"`` -> ``["onnx", "int8"]``, checked."""
    names = [t.strip() for t in text.split(",") if t.strip()]
    known = PERCEPTION_CONFIGS + VITLR_BACKENDS
    bad = [n for n in names if n not in known]
    if bad or not names:
        raise ConfigError(f"--backends {text!r} names unknown configurations {bad}", f"use some of: {', '.join(known)}")
    return names


def _spec(name: str, duration_s: float, seed: int, pipeline: str) -> EpisodeSpec:
    vitlr = name in VITLR_BACKENDS
    return EpisodeSpec(
        scene="cross4",
        agent="stop_line",
        perception="vitlr3" if vitlr else name,
        backend=name if vitlr else "rknn",
        seed=seed,
        duration_s=duration_s,
        pipeline=pipeline,
    )


def bench_loop(
    duration_s: float = 30.0, seed: int = 0, backends=DEFAULT_BACKENDS, profile: bool = False, progress=None
) -> dict:
    """Real-time factors of ``backends`` on cross4 (``duration_s`` simulated seconds, ``seed``)."""
    say = progress or (lambda line: None)
    out = {"scene": "cross4", "duration_s": duration_s, "seed": seed, "agent": "stop_line", "runs": []}
    for name in backends:
        rendered = name not in ("none", "truth")
        entry: dict = {"config": name, "perception": "vitlr3" if name in VITLR_BACKENDS else name}
        reports = {}
        for mode in ("on", "off") if rendered else ("off",):
            label = "pipelined" if mode == "on" else "sequential"
            say(f"bench loop: {name} {label}")
            try:
                figures, reports[mode] = _run(_spec(name, duration_s, seed, mode), profile and mode == "off")
            except TlsimError as err:
                entry["unavailable"] = str(err)
                break
            entry[label] = figures
        if "unavailable" not in entry:
            if len(reports) == 2:
                entry["pipelined_over_sequential"] = round(
                    entry["pipelined"]["realtime_factor"] / entry["sequential"]["realtime_factor"], 3
                )
                entry["reports_identical"] = reports["on"] == reports["off"]
            best = max(entry[k]["realtime_factor"] for k in ("pipelined", "sequential") if k in entry)
            entry["realtime_factor"] = best
        out["runs"].append(entry)
    return out


def _run(spec: EpisodeSpec, profile: bool) -> tuple[dict, str]:
    _reset_peak_rss()
    with Resources() as res:
        t0 = time.perf_counter()
        loop = build(spec, resources=res)
        build_s = time.perf_counter() - t0
        loop.reset()
        profiles = _instrument(loop) if profile else None
        result = loop.run()
        worker_rss = sum(_peak_rss_mb(pid) for pid in (loop.workers.pids if loop.workers is not None else ()))
        main_rss = _peak_rss_mb("self")
        report = episode_report(spec, result, loop)
    steps = max(len(result.records), 1)
    figures = {
        "realtime_factor": round(result.sim_s / result.wall_s, 3),
        "sim_s": round(result.sim_s, 2),
        "wall_s": round(result.wall_s, 2),
        "build_s": round(build_s, 2),
        "steps_per_s": round(steps / result.wall_s, 2),
        "ms_per_step": {k: round(v / steps * 1000, 2) for k, v in result.timings.items()},
        "peak_rss_mb": round(main_rss + worker_rss, 1),
        "peak_rss_workers_mb": round(worker_rss, 1),
        "false_go_frames": report["false_go_frames"],
        "green_start_delay_median_s": report["green_start_delay_median_s"],
        "selector_accuracy_by_distance": {k: b["accuracy"] for k, b in report["selector"]["by_distance"].items()},
    }
    if profiles is not None:
        figures["profile"] = {stage: _top(p, steps) for stage, p in profiles.items()}
    comparable = {k: v for k, v in report.items() if k not in _VOLATILE}
    return figures, json.dumps(comparable, sort_keys=True)


# ---------------------------------------------------------------------------- profiling
def _instrument(loop) -> dict:
    """Wrap each stage's entry points in its own profiler (stages never nest)."""
    stages = {
        "traffic": [(loop.session, "step"), (loop.session, "vehicles"), (loop.session, "all_tls_states")],
        "render": [(loop.frames, "capture")] if loop.frames is not None else [],
        "perception": [(loop.sensing.recognizer, "infer")] if hasattr(loop.sensing, "recognizer") else [],
        "selector": [(loop.selector, "select")],
        "agent": [(loop.agent, "act")],
        "judge": [(loop.judge, "update")],
    }
    profiles = {}
    for stage, points in stages.items():
        if not points:
            continue
        prof = profiles[stage] = cProfile.Profile()
        for obj, attr in points:
            setattr(obj, attr, _profiled(getattr(obj, attr), prof))
    return profiles


def _profiled(fn, prof: cProfile.Profile):
    def wrapper(*args, **kwargs):
        prof.enable()
        try:
            return fn(*args, **kwargs)
        finally:
            prof.disable()

    return wrapper


def _top(prof: cProfile.Profile, steps: int, n: int = 8) -> list[dict]:
    stats = pstats.Stats(prof)
    rows = []
    for (file, line, func), (_, ncalls, tottime, cumtime, _) in stats.stats.items():
        if func == "<method 'disable' of '_lsprof.Profiler' objects>":
            continue
        where = f"{Path(file).name}:{line}" if line else file
        rows.append((tottime, func, where, ncalls, cumtime))
    rows.sort(reverse=True)
    return [
        {"function": f"{func} ({where})", "own_ms_per_step": round(1e3 * tot / steps, 3), "calls": calls}
        for tot, func, where, calls, _ in rows[:n]
    ]


# ---------------------------------------------------------------------------- memory
def _reset_peak_rss() -> None:
    try:  # Linux: "5" resets the peak resident set size of this process
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass


def _peak_rss_mb(pid) -> float:
    """VmHWM of ``pid`` (or ``"self"``) [MB]; 0 where /proc is missing."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def summary_lines(result: dict) -> list[str]:
    """One line per configuration: real-time factors and the pipelined/sequential ratio."""
    lines = []
    for run in result["runs"]:
        if "unavailable" in run:
            lines.append(f"{run['config']:>9}: unavailable ({run['unavailable']})")
            continue
        parts = [f"{k} {run[k]['realtime_factor']:.2f}x" for k in ("pipelined", "sequential") if k in run]
        ratio: Optional[float] = run.get("pipelined_over_sequential")
        tail = f", pipelined/sequential {ratio:.2f}, same report: {run['reports_identical']}" if ratio else ""
        rss = max(run[k]["peak_rss_mb"] for k in ("pipelined", "sequential") if k in run)
        lines.append(f"{run['config']:>9}: {', '.join(parts)}{tail}, peak RSS {rss:.0f} MB")
        lines.append(f"{'':>9}  selector accuracy by distance: {_by_distance(run)}")
    return lines


def _by_distance(run: dict) -> str:
    """``"0-50 m 0.99, 50-100 m 0.97, ..."`` ("-" for an empty bin, or perception that is not scored)."""
    figures = run.get("sequential") or run.get("pipelined") or {}
    accs = figures.get("selector_accuracy_by_distance") or {}
    return ", ".join(f"{k} m {'-' if a is None else f'{a:.3f}'}" for k, a in accs.items()) or "-"
