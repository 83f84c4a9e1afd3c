"""Real-time factor of the full closed loop on cross4, per perception backend, with its time split.

Each configuration runs the same seeded episode (stop_line agent); the split covers traffic,
render, perception, selector, agent and judge. Backends whose model is not available are
reported with the reason instead of a number.
"""

from __future__ import annotations

from tlsim.errors import TlsimError
from tlsim.hdmap.map import HDMap
from tlsim.loop import ClosedLoop
from tlsim.planning import load_agent
from tlsim.recognition.factory import make_recognizer
from tlsim.scenes import load_scene

CONFIGS = (("oracle", None), ("vitlr3", "rknn"), ("vitlr3", "onnx"), ("vitlr3", "torch"), ("none", None))


def bench_loop(duration_s: float = 30.0, seed: int = 0) -> dict:
    scene = load_scene("cross4")
    hdmap = HDMap.from_scene(scene)
    out = {"scene": scene.name, "duration_s": duration_s, "seed": seed, "runs": []}
    for perception, backend in CONFIGS:
        entry = {"perception": perception, "backend": backend}
        try:
            recognizer = make_recognizer(perception, backend or "rknn")
        except TlsimError as err:
            entry["unavailable"] = str(err)
            out["runs"].append(entry)
            continue
        result = ClosedLoop(scene, hdmap, load_agent("stop_line"), recognizer, seed=seed, duration_s=duration_s).run()
        total = sum(result.timings.values())
        entry.update({
            "realtime_factor": round(result.sim_s / result.wall_s, 3),
            "sim_s": round(result.sim_s, 2), "wall_s": round(result.wall_s, 2),
            "split": {k: round(v / total, 3) for k, v in result.timings.items()} if total else {},
            "ms_per_step": {k: round(v / max(len(result.records), 1) * 1000, 2) for k, v in result.timings.items()},
        })
        out["runs"].append(entry)
    return out
