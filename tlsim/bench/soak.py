"""``python -m tlsim.bench soak --minutes M``: back-to-back env episodes in one process, for leaks.

Runs ``tlsim/TrafficLight-v0`` episode after episode (each ``reset`` builds a new episode, as a
training loop does) for ``minutes`` of wall time and samples, at the start, after the first
episode (the warm-up: imports, the recognizer, the worker processes) and at the end:

* the process's resident memory (RSS) [MiB], and that of its process tree (the workers too);
* its open file descriptors;
* the loop's shared-memory blocks under ``/dev/shm`` (``tlsim-<pid>-*``, named by this process);
* its child processes (the camera mode's render and recognition workers, SUMO under TraCI).

Growth is reported from the warm-up sample to the end, per episode, so that start-up costs do not
read as a leak, and as least-squares slopes over every episode after the first and over the
second half alone: memory that is still settling (allocator arenas, caches filling) flattens out
in the second half, a leak keeps its slope. The default is the pipelined camera mode with ViTLR-3 on ``int8``: it has the most
moving parts (worker processes, shared frame rings).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Callable, Optional

import gymnasium as gym
import numpy as np
import psutil

import tlsim  # noqa: F401  (registers tlsim/TrafficLight-v0)

DEFAULT_CONFIG = {
    "perception": "vitlr3",
    "backend": "int8",
    "pipeline": "auto",
    "observation": {"type": "camera"},
    "time_limit_s": 20.0,
}


def sample(ignore: frozenset = frozenset()) -> dict:
    """RSS [MiB], open fds, /dev/shm segments and live child processes of this process, now.

    ``ignore``: pids of children that were there before the soak (a test runner's, say): not counted.
    """
    me = psutil.Process()
    shm = Path("/dev/shm")
    kids = [k for k in _children(me) if k.pid not in ignore]
    tree = me.memory_info().rss + sum(_rss(k) for k in kids)
    return {
        "rss_mib": round(me.memory_info().rss / 2**20, 1),
        "tree_rss_mib": round(tree / 2**20, 1),
        "children_rss_mib": {_role(k): round(_rss(k) / 2**20, 1) for k in kids},
        "open_fds": me.num_fds(),
        # the loop names its blocks tlsim-<pid>-<hex> (tlsim.loop.frames): other processes' are not counted
        "shm_segments": len(list(shm.glob(f"tlsim-{os.getpid()}-*"))) if shm.is_dir() else None,
        "children": len(kids),
    }


def _role(proc) -> str:
    """A child's name for the report: the loop worker's role (``render``, ``recognize``) or its pid."""
    try:
        args = proc.cmdline()
    except psutil.Error:
        return str(proc.pid)
    if "tlsim.loop.worker_main" in args:
        i = args.index("tlsim.loop.worker_main")
        if i + 1 < len(args):
            return f"{args[i + 1]}-{proc.pid}"
    return f"{os.path.basename(args[0]) if args else 'child'}-{proc.pid}"


def _rss(proc) -> int:
    try:
        return proc.memory_info().rss
    except psutil.Error:  # it exited between the listing and now
        return 0


def slope(values: list[float]) -> Optional[float]:
    """The least-squares slope of ``values`` against their index [unit per step], or None (< 2)."""
    if len(values) < 2:
        return None
    return round(float(np.polyfit(np.arange(len(values), dtype=float), np.asarray(values, float), 1)[0]), 3)


def by_role(trace: list[dict]) -> dict:
    """Per worker role: RSS after the first episode, its peak and its last value [MiB], and the peak's growth [%].

    The figures follow the role across processes: a :class:`~tlsim.loop.build.Resources` replaces
    its worker pool every ``POOL_EPISODES`` episodes, and ``replaced`` counts the processes after the first.
    """
    out: dict = {}
    for t in trace:
        for name, mib in t["children_rss_mib"].items():
            role, _, pid = name.rpartition("-")
            if role not in ("render", "recognize"):
                continue
            r = out.setdefault(role, {"first_mib": mib, "peak_mib": mib, "pids": []})
            r["peak_mib"] = max(r["peak_mib"], mib)
            r["last_mib"] = mib
            if pid not in r["pids"]:
                r["pids"].append(pid)
    for r in out.values():
        r["peak_growth_pct"] = round(100.0 * (r["peak_mib"] - r["first_mib"]) / r["first_mib"], 2)
        r["replaced"] = len(r.pop("pids")) - 1
    return out


def _children(me) -> list:
    """Live child processes, less multiprocessing's resource tracker (one per process, by design)."""
    out = []
    for child in me.children(recursive=True):
        try:
            if child.is_running() and "resource_tracker" not in " ".join(child.cmdline()):
                out.append(child)
        except psutil.Error:
            continue
    return out


def bench_soak(
    minutes: float = 10.0,
    config: Optional[dict] = None,
    seed: int = 0,
    progress: Optional[Callable[[str], None]] = None,
) -> dict:
    """Run episodes for ``minutes``; returns the samples, the episode count and the growth figures."""
    cfg = dict(DEFAULT_CONFIG if config is None else config)
    before = frozenset(k.pid for k in _children(psutil.Process()))
    start = sample(before)
    env = gym.make("tlsim/TrafficLight-v0", config=cfg)
    action = np.array([0.5], np.float32)
    episodes, steps = 0, 0
    warm = None
    trace: list[dict] = []
    deadline = time.perf_counter() + minutes * 60.0
    try:
        while time.perf_counter() < deadline or episodes < 3:  # a slope needs two after the warm-up
            env.reset(seed=seed + episodes)
            done = False
            while not done:
                _, _, term, trunc, _ = env.step(action)
                steps += 1
                done = term or trunc
            episodes += 1
            now = sample(before)
            trace.append({"episode": episodes, "steps": steps, **now})
            if episodes == 1:
                warm = now
            if progress:
                progress(f"soak: episode {episodes}, {steps} steps, {now}")
        end = sample(before)
    finally:
        env.close()
    time.sleep(1.0)  # let the workers' exits be reaped
    after_close = sample(before)
    later = max(episodes - 1, 1)
    settled = trace[1:]  # after the warm-up episode
    half = settled[len(settled) // 2 :]
    return {
        "config": cfg,
        "pid": os.getpid(),
        "episodes": episodes,
        "steps": steps,
        "start": start,
        "after_first_episode": warm,
        "end_before_close": end,
        "after_close": after_close,
        "rss_growth_mib_per_episode": round((end["rss_mib"] - warm["rss_mib"]) / later, 3),
        "rss_slope_mib_per_episode": slope([t["rss_mib"] for t in settled]),
        "rss_slope_second_half_mib_per_episode": slope([t["rss_mib"] for t in half]),
        "tree_rss_slope_mib_per_episode": slope([t["tree_rss_mib"] for t in settled]),
        "tree_rss_slope_second_half_mib_per_episode": slope([t["tree_rss_mib"] for t in half]),
        "workers": by_role(trace),
        "per_episode": trace,
        "fd_growth": end["open_fds"] - warm["open_fds"],
        "shm_growth": (end["shm_segments"] or 0) - (warm["shm_segments"] or 0),
        "children_left_after_close": after_close["children"],
        "shm_left_after_close": (after_close["shm_segments"] or 0) - (start["shm_segments"] or 0),
    }
