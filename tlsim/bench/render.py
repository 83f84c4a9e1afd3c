"""Rendering throughput: render + ISP + ground truth on cross4 with traffic, in one process.

Both renderers are measured in the same run; the figure of merit is the chosen (``auto``)
renderer's frames/s, with TinyRenderer as the baseline ratio. Per frame, ``render_ms`` is pybullet's
render, ``isp_ms`` the ISP and ``other_ms`` everything else of the wall time (SUMO step, vehicle sync,
base light, lamps, ground truth); ``noise_ms`` is the CPU time of the sensor-noise field, drawn on a
worker thread while pybullet renders, so it overlaps ``render_ms`` and is in no other figure.
"""

from __future__ import annotations

import math
import time

from tlsim.hdmap.map import HDMap
from tlsim.render import renderer as renderer_module
from tlsim.render.camera import Pose
from tlsim.render.renderer import Renderer
from tlsim.scenes import load_scene
from tlsim.traffic.session import SessionConfig, TrafficSession


def _measure(scene, hdmap, renderer: str, frames: int, seed: int) -> tuple[str, float, dict]:
    stages = {"render_ms": 0.0, "isp_ms": 0.0, "noise_ms": 0.0}
    with (
        TrafficSession(scene, SessionConfig(seed=seed)) as session,
        Renderer(hdmap, scene.spec.conditions, scene.spec.occluders, seed=seed, renderer=renderer) as rend,
    ):
        while session.time_s < 60.0:
            session.step()
        backend_capture, isp_process = rend.backend.capture, rend.isp.process

        def timed(fn, key, clock=time.perf_counter):
            def wrapper(*a, **k):
                t = clock()
                out = fn(*a, **k)
                stages[key] += clock() - t
                return out

            return wrapper

        rend.backend.capture = timed(backend_capture, "render_ms")
        rend.isp.process = timed(isp_process, "isp_ms")
        standard_normal = renderer_module.standard_normal
        # the worker's CPU time: its wall time includes waiting for the GIL that pybullet holds
        renderer_module.standard_normal = timed(standard_normal, "noise_ms", time.thread_time)
        try:
            y = -200.0
            for k in range(frames + 3):
                if k == 3:  # first frames warm caches and the GL context
                    t0 = time.perf_counter()
                    stages = dict.fromkeys(stages, 0.0)
                session.step()
                rend.sync(session.vehicles(), around_xy=(4.8, y))
                pose = Pose(4.8, y, 0.0, math.pi / 2)
                rend.capture(pose, session.time_s, session.all_tls_states(), 12.0)
                y += 0.8
            wall = time.perf_counter() - t0
        finally:
            renderer_module.standard_normal = standard_normal
        name = rend.renderer_name
    per = {k: round(v / frames * 1000, 2) for k, v in stages.items()}
    per["other_ms"] = round(wall / frames * 1000 - per["render_ms"] - per["isp_ms"], 2)
    return name, frames / wall, per


def bench_render(frames: int = 100, seed: int = 0) -> dict:
    """Frames/s of render + ISP + ground truth at 640x384 on cross4 with traffic."""
    scene = load_scene("cross4")
    hdmap = HDMap.from_scene(scene)
    name, fps, stages = _measure(scene, hdmap, "auto", frames, seed)
    tiny_name, tiny_fps, tiny_stages = _measure(scene, hdmap, "tiny", max(20, frames // 3), seed)
    return {
        "renderer": name,
        "width": 640,
        "height": 384,
        "frames_per_s": round(fps, 2),
        "stages": stages,
        "baseline": {"renderer": tiny_name, "frames_per_s": round(tiny_fps, 2), "stages": tiny_stages},
        "speedup_vs_tiny": round(fps / tiny_fps, 2),
        "frames": frames,
    }
