"""``python -m tlsim.render.preview --scene cross4 --out sheet.png``: a contact sheet across conditions.

Rows show day, sun glare, overexposure, night, occlusion by a truck ahead, and LED flicker
(short exposure), each from the ego approaching its signal, with ground-truth boxes drawn:
colour = state, solid = visible, thin = occluded; the label gives state, visibility and
distance, ``R`` marks heads relevant to the ego lane and ``F`` a flickered-dark frame.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace

import cv2
import numpy as np

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_bytes
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.routes import auto_ego_route
from tlsim.render.clips import ClipSpec, render_clip
from tlsim.scenes import load_scene
from tlsim.scenes.schema import ExposureSpec, FlickerSpec, Occluder, SunSpec

BOX_BGR = {"red": (60, 60, 255), "yellow": (0, 210, 255), "green": (80, 230, 80), "off": (200, 200, 200)}


def presets(scene, hdmap, seed: int):
    """``[(label, ClipSpec)]`` for the sheet's rows."""
    base = scene.spec.conditions
    ego = scene.spec.ego or auto_ego_route(hdmap, seed)
    # Start about 75 m before the stop line; after the 2 s lead-in the heads are some 50 m ahead.
    lane_len = hdmap.lanes[ego.start_lane].length_m
    ego = replace(ego, depart_pos_m=max(0.0, lane_len - 75.0), depart_speed_mps=13.0)
    heading = hdmap.lanes[ego.start_lane].heading_at_end()
    sun_az = (90.0 - math.degrees(heading)) % 360.0  # the sun straight ahead
    calm = replace(base.exposure, mode="constant", ev_mean=0.0)
    rows = [
        ("day", replace(base, time_of_day_h=13.0, exposure=calm, led_flicker=FlickerSpec(enabled=False))),
        (
            "sun glare",
            replace(
                base,
                time_of_day_h=18.0,
                sun=SunSpec(azimuth_deg=sun_az, elevation_deg=4.0),
                exposure=calm,
                led_flicker=FlickerSpec(enabled=False),
            ),
        ),
        (
            "overexposed",
            replace(
                base,
                time_of_day_h=13.0,
                exposure=ExposureSpec(mode="constant", ev_mean=2.5),
                led_flicker=FlickerSpec(enabled=False),
            ),
        ),
        ("night", replace(base, time_of_day_h=22.5, exposure=calm, led_flicker=FlickerSpec(enabled=False))),
        ("occluded", replace(base, time_of_day_h=11.0, exposure=calm, led_flicker=FlickerSpec(enabled=False))),
        (
            "flicker",
            replace(
                base,
                time_of_day_h=12.0,
                exposure=ExposureSpec(mode="constant", ev_mean=-2.0),
                led_flicker=FlickerSpec(enabled=True, pwm_hz=100.0, duty=0.35),
            ),
        ),
    ]
    out = []
    for label, cond in rows:
        occ = tuple(scene.spec.occluders)
        if label == "occluded":
            # A parked truck on the ego's lane between it and the stop line, as a bus or truck ahead would stand.
            lane = hdmap.lanes[ego.start_lane]
            occ = occ + (Occluder(kind="parked_truck", lane=ego.start_lane, pos_m=lane.length_m - 12.0, lateral_m=0.0),)
        out.append((label, ClipSpec(seed=seed, ego=ego, conditions=cond, occluders=occ, frames=3, skip_frames=30)))
    return out


def draw_truth(image: np.ndarray, lights, scale: int = 1) -> np.ndarray:
    """Ground-truth boxes and labels on a BGR copy of an RGB frame (upscaled by ``scale``)."""
    img = cv2.cvtColor(image, cv2.COLOR_RGB2BGR)
    if scale != 1:
        img = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
    for light in lights:
        u0, v0, u1, v1 = [int(round(c * scale)) for c in light.box]
        color = BOX_BGR[light.state]
        cv2.rectangle(img, (u0 - 1, v0 - 1), (u1 + 1, v1 + 1), color, 2 if light.visibility >= 0.8 else 1)
        tag = (
            f"{light.state[0].upper()} {light.visibility:.2f} {light.distance_m:.0f}m"
            + (" R" if light.relevant else "")
            + (" F" if light.flickered_dark else "")
        )
        cv2.putText(img, tag, (u0, max(v0 - 4, 10)), cv2.FONT_HERSHEY_SIMPLEX, 0.35, color, 1, cv2.LINE_AA)
    return img


def make_sheet(scene_name: str, out: str, seed: int = 0, renderer: str = "auto") -> str:
    scene = load_scene(scene_name)
    hdmap = HDMap.from_scene(scene)
    tiles = []
    for label, spec in presets(scene, hdmap, seed):
        frames = list(render_clip(scene, hdmap, spec, renderer=renderer))
        if not frames:
            raise TlsimError(
                f"preview: the '{label}' clip produced no frames", "use a scene whose ego route is long enough"
            )
        pick = frames[-1]
        if label == "flicker":
            pick = next((f for f in frames if any(l.flickered_dark for l in f.frame.lights)), pick)
        img = draw_truth(pick.frame.image, pick.frame.lights)
        e = pick.frame.exposure
        cv2.putText(
            img,
            f"{label}  t={pick.frame.t_s:.1f}s  exp={e.exposure_s * 1000:.2f}ms  gain={e.gain_db:.1f}dB  v={pick.ego_speed_mps:.1f}m/s",
            (8, 18),
            cv2.FONT_HERSHEY_SIMPLEX,
            0.5,
            (255, 255, 255),
            1,
            cv2.LINE_AA,
        )
        tiles.append(img)
    rows = [np.hstack(tiles[i : i + 2]) for i in range(0, len(tiles), 2)]
    sheet = np.vstack(rows)
    ok, data = cv2.imencode(".png", sheet)
    atomic_write_bytes(out, data.tobytes())
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tlsim.render.preview", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--scene", default="cross4")
    parser.add_argument("--out", default="sheet.png")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--renderer", choices=["auto", "egl", "tiny"], default="auto")
    args = parser.parse_args(argv)
    try:
        print(f"wrote {make_sheet(args.scene, args.out, args.seed, args.renderer)}")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
