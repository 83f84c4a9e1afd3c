"""What each clip of the synthetic dataset varies, drawn from the dataset seed.

:func:`plan_clip` draws a :class:`ClipPlan` (scene, start distance, signal timing, outages,
exposure, time of day, weather, glare, LED flicker, JPEG, occluders, traffic density) from a
stream of its own per clip and attempt, so a clip's plan depends only on ``(seed, index,
attempt, mix)``; :func:`plan_conditions` and :func:`plan_occluders` turn it into what the
renderer takes. Changing a draw here changes every dataset generated from then on.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from tlsim.errors import TlsimError
from tlsim.hdmap.map import HDMap
from tlsim.scenes.schema import Conditions, EgoRoute, ExposureSpec, FlickerSpec, Occluder, SunSpec

SCENE_WEIGHTS = (("cross4", 0.35), ("tjunction", 0.2), ("corridor", 0.25), ("grid", 0.2))
GRIDS = (  # netgenerate variants: (grid number, length [m], lanes); 150 m arms attached at the fringe
    (3, 220.0, 2),
    (4, 180.0, 1),
    (3, 260.0, 3),
)


@dataclass(frozen=True)
class ClipPlan:
    """What one clip varies (kept in its labels as provenance)."""

    clip_id: str
    seed: int
    scene: str
    approach_m: float
    warmup_s: float
    depart_speed_mps: float
    skip_frames: int
    time_of_day_h: float
    weather: str
    exposure_mode: str
    ev_mean: float
    ev_std: float
    glare: bool
    flicker: bool
    pwm_hz: float
    duty: float
    jpeg_quality: Optional[int]
    extra_occluders: int
    traffic_scale: float
    signal_mode: str


def clip_seed(seed: int, index: int, attempt: int = 0) -> int:
    return zlib.crc32(f"{seed}:{index}:{attempt}".encode()) & 0x7FFFFFFF


#: Plan distributions: ``default`` (the main dataset) and ``near-rare`` (extra training data).
MIXES = ("default", "near-rare")


def check_mix(mix: str) -> None:
    if mix not in MIXES:
        raise TlsimError(f"dataset mix {mix!r} is unknown", f"use one of {', '.join(MIXES)}")


def plan_clip(seed: int, index: int, attempt: int = 0, mix: str = "default") -> ClipPlan:
    """Draw clip ``index``'s variation from the dataset ``seed``.

    ``mix="near-rare"`` redraws, from a stream of its own (so the rest of the plan is the
    default one), the start distance (12-45 m for 75 % of the clips, else 45-80 m: the ego
    passes 20 m within the clip) and the signal mode (normal 40 %, off 30 %, blink 30 %).
    """
    check_mix(mix)
    plan = _default_plan(seed, index, attempt)
    if mix == "near-rare":
        rng = np.random.default_rng([plan.seed, 1])
        approach = float(rng.uniform(12, 45) if rng.random() < 0.75 else rng.uniform(45, 80))
        mode = str(rng.choice(["normal", "off", "blink"], p=[0.4, 0.3, 0.3]))
        plan = replace(plan, approach_m=approach, signal_mode=mode)
    return plan


def _default_plan(seed: int, index: int, attempt: int) -> ClipPlan:
    # Every draw comes from the one clip_seed stream in this fixed order: reordering or adding a
    # draw changes every clip after it (test_the_default_plan_stream_is_unchanged pins data/stld).
    cs = clip_seed(seed, index, attempt)
    rng = np.random.default_rng(cs)
    names, weights = zip(*SCENE_WEIGHTS)
    scene = str(rng.choice(names, p=np.array(weights) / sum(weights)))
    if scene == "grid":
        scene = f"grid{int(rng.integers(len(GRIDS)))}"
    u = rng.random()
    if u < 0.62:
        tod = float(rng.uniform(8.0, 16.5))
    elif u < 0.8:
        tod = float(rng.choice([rng.uniform(5.6, 7.0), rng.uniform(17.3, 18.6)]))
    else:
        tod = float(rng.choice([rng.uniform(19.5, 24.0), rng.uniform(0.0, 5.0)]))
    weather = str(rng.choice(["clear", "overcast", "rain"], p=[0.7, 0.2, 0.1]))
    mode = str(rng.choice(["random_walk", "constant", "ramp"], p=[0.6, 0.25, 0.15]))
    ev_mean = float(rng.normal(0.0, 0.5))
    e = rng.random()
    if e < 0.12:
        ev_mean = float(rng.uniform(1.5, 3.0))  # overexposed
    elif e < 0.2:
        ev_mean = float(rng.uniform(-3.0, -1.5))  # underexposed, short exposure
    flicker = bool(rng.random() < 0.45)
    day = 7.0 <= tod <= 17.0
    return ClipPlan(
        clip_id=f"c{index:05d}",
        seed=cs,
        scene=scene,
        approach_m=float(
            rng.choice([rng.uniform(12, 45), rng.uniform(45, 110), rng.uniform(100, 170)], p=[0.35, 0.4, 0.25])
        ),
        warmup_s=float(rng.uniform(10.0, 130.0)),
        depart_speed_mps=float(rng.uniform(3.0, 13.5)),
        skip_frames=int(rng.integers(0, 45)),
        time_of_day_h=tod,
        weather=weather,
        exposure_mode=mode,
        ev_mean=ev_mean,
        ev_std=float(rng.uniform(0.15, 0.8)),
        glare=bool(day and rng.random() < 0.15),
        flicker=flicker,
        pwm_hz=float(rng.uniform(80.0, 200.0)),
        duty=float(rng.uniform(0.25, 0.6)),
        jpeg_quality=int(rng.integers(60, 96)) if rng.random() < 0.5 else None,
        extra_occluders=int(rng.choice([0, 0, 1, 2, 3])),
        traffic_scale=float(rng.uniform(0.5, 1.6)),
        signal_mode=str(rng.choice(["normal", "off", "blink"], p=[0.86, 0.07, 0.07])),
    )


def plan_conditions(plan: ClipPlan, heading_rad: float) -> Conditions:
    """The clip's sensing conditions; with glare the sun stands low ahead of the ego's heading ``heading_rad`` [rad]."""
    sun = SunSpec()
    if plan.glare:
        rng = np.random.default_rng(plan.seed + 1)
        sun = SunSpec(
            azimuth_deg=(90.0 - math.degrees(heading_rad) + rng.uniform(-12, 12)) % 360.0,
            elevation_deg=float(rng.uniform(2.0, 12.0)),
        )
    exposure = ExposureSpec(
        mode=plan.exposure_mode,
        ev_mean=plan.ev_mean,
        ev_std=plan.ev_std,
        tau_s=2.0,
        ev_end=plan.ev_mean + 1.5,
        ramp_s=2.0,
    )
    return Conditions(
        time_of_day_h=plan.time_of_day_h,
        exposure=exposure,
        sun=sun,
        weather=plan.weather,
        led_flicker=FlickerSpec(enabled=plan.flicker, pwm_hz=plan.pwm_hz, duty=plan.duty),
        jpeg_quality=plan.jpeg_quality,
    )


def plan_occluders(plan: ClipPlan, hdmap: HDMap, ego: EgoRoute) -> tuple[Occluder, ...]:
    """The plan's extra occluders (trees, parked trucks, signs) at the kerb of the ego's start edge."""
    rng = np.random.default_rng(plan.seed + 2)
    out = []
    lanes = [ego.start_lane]
    for _ in range(plan.extra_occluders):
        lane = hdmap.lanes[lanes[0]]
        kind = str(rng.choice(["tree", "parked_truck", "sign"], p=[0.5, 0.3, 0.2]))
        lateral = {"tree": -rng.uniform(3.3, 4.5), "parked_truck": -3.0, "sign": -2.8}[kind] - 0.5 * (
            lane.width_m - 3.2
        )
        kerb = hdmap.lanes_of_edge(lane.edge_id)[0]
        out.append(
            Occluder(
                kind=kind,
                lane=kerb,
                pos_m=float(rng.uniform(0.3, 0.95) * hdmap.lanes[kerb].length_m),
                lateral_m=float(lateral),
            )
        )
    return tuple(out)
