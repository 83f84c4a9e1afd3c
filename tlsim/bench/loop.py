"""Real-time factor of the full closed loop on cross4, per perception backend, with its time split.

Each configuration runs the same seeded episode (stop_line agent), built from an
:class:`~tlsim.loop.EpisodeSpec`; the split covers traffic, render, perception, selector, agent and
judge. Backends whose model is not available are reported with the reason instead of a number.
"""

from __future__ import annotations

from tlsim.errors import TlsimError
from tlsim.loop import EpisodeSpec, Resources, build

CONFIGS = (("gt-boxes", None), ("vitlr3", "rknn"), ("vitlr3", "onnx"), ("vitlr3", "torch"), ("none", None))


def bench_loop(duration_s: float = 30.0, seed: int = 0) -> dict:
    resources = Resources()  # one scene and map for every configuration
    out = {"scene": "cross4", "duration_s": duration_s, "seed": seed, "runs": []}
    for perception, backend in CONFIGS:
        entry = {"perception": perception, "backend": backend}
        spec = EpisodeSpec(
            scene="cross4",
            agent="stop_line",
            perception=perception,
            backend=backend or "rknn",
            seed=seed,
            duration_s=duration_s,
        )
        try:
            loop = build(spec, resources=resources)
        except TlsimError as err:
            entry["unavailable"] = str(err)
            out["runs"].append(entry)
            continue
        result = loop.run()
        total = sum(result.timings.values())
        entry.update(
            {
                "realtime_factor": round(result.sim_s / result.wall_s, 3),
                "sim_s": round(result.sim_s, 2),
                "wall_s": round(result.wall_s, 2),
                "split": {k: round(v / total, 3) for k, v in result.timings.items()} if total else {},
                "ms_per_step": {k: round(v / max(len(result.records), 1) * 1000, 2) for k, v in result.timings.items()},
            }
        )
        out["runs"].append(entry)
    return out
