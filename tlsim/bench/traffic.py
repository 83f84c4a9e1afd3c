"""SUMO stepping throughput for a scene with traffic.

Two numbers from the same run: bare ``simulationStep`` throughput, and throughput
when every step also reads all vehicle and signal states (what the closed loop
pays per frame). Their ratio is the read overhead.
"""

from __future__ import annotations

import time

from tlsim.scenes import load_scene
from tlsim.traffic.session import SessionConfig, TrafficSession


def bench_traffic(scene_name: str = "cross4", seed: int = 0, warmup_s: float = 60.0, steps: int = 3000) -> dict:
    """Measure steps/s on ``scene_name`` after ``warmup_s`` of simulated warm-up (traffic builds up).

    Returns:
        ``{"scene", "sumo_steps_per_s", "vehicles_mean", "steps_per_s_with_reads", "read_overhead_ratio",
        "step_length_s", "steps"}``.
    """
    scene = load_scene(scene_name)
    results = {}
    for mode in ("bare", "reads"):
        with TrafficSession(scene, SessionConfig(seed=seed)) as session:
            while session.time_s < warmup_s:
                session.step()
            counts = 0
            t0 = time.perf_counter()
            for _ in range(steps):
                session.step()
                if mode == "reads":
                    session.vehicles()
                    session.all_tls_states()
                counts += session.vehicle_count()
            wall = time.perf_counter() - t0
            results[mode] = (steps / wall, counts / steps, session.step_length_s)
    bare, reads = results["bare"], results["reads"]
    return {
        "scene": scene.name,
        "sumo_steps_per_s": round(bare[0], 1),
        "vehicles_mean": round(bare[1], 1),
        "steps_per_s_with_reads": round(reads[0], 1),
        "read_overhead_ratio": round(bare[0] / reads[0], 3),
        "step_length_s": bare[2],
        "steps": steps,
    }
