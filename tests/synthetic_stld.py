"""A tiny synthetic dataset written in the exact STLD format, for the ViTLR and deployment tests.

Each clip is a few frames of a dark noisy street with traffic-light heads: dark vertical
rectangles holding three lamp positions, the lit one a coloured disc (red top, yellow middle,
green bottom; "off" shows none). Heads drift and grow a little from frame to frame, like an
approach. Some frames image a lamp dark (``flickered_dark``, the label keeps the true state) and
one head per clip is mostly hidden (visibility 0.1, an ignore region under the default policy).
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

W, H = 160, 96
FRAMES = 8
_COLOURS = {"red": (230, 30, 20), "yellow": (240, 190, 20), "green": (30, 220, 80)}
_SLOT = {"red": 0, "yellow": 1, "green": 2}
_STATE6 = {"red": "RED", "yellow": "YELLOW", "green": "GREEN", "off": "OFF"}


def _light_box(u: float, v: float, scale: float) -> list[float]:
    w, h = 6.0 * scale, 15.0 * scale
    return [u, v, u + w, v + h]


def _draw_head(img: np.ndarray, box, state: str, lit: bool, hidden_frac: float) -> None:
    u0, v0, u1, v1 = box
    cv2.rectangle(img, (round(u0), round(v0)), (round(u1) - 1, round(v1) - 1), (25, 25, 25), -1)
    if state in _SLOT and lit:
        cy = v0 + (v1 - v0) * (_SLOT[state] + 0.5) / 3
        cx = (u0 + u1) / 2
        r = max(1, round((u1 - u0) * 0.38))
        cv2.circle(img, (round(cx), round(cy)), r, _COLOURS[state], -1)
    if hidden_frac > 0:  # an occluder (a truck roof, a sign) over the lower part of the head
        cut = round(v1 - (v1 - v0) * hidden_frac)
        cv2.rectangle(img, (round(u0) - 2, cut), (round(u1) + 2, round(v1) + 2), (90, 80, 70), -1)


def write_synthetic_stld(
    root: Path, n_clips: int = 6, frames: int = FRAMES, seed: int = 0, splits: dict | None = None
) -> Path:
    """Write an STLD dataset under ``root`` and return ``root``."""
    rng = np.random.default_rng(seed)
    ids = [f"c{i:05d}" for i in range(n_clips)]
    states = ["red", "green", "yellow", "off"]
    for ci, clip_id in enumerate(ids):
        folder = root / "clips" / clip_id
        folder.mkdir(parents=True, exist_ok=True)
        night = ci % 3 == 2
        n_heads = 2 + ci % 2
        heads = []
        for k in range(n_heads):
            heads.append(
                {
                    "u": float(rng.uniform(8, W - 30)),
                    "v": float(rng.uniform(4, H - 40)),
                    "du": float(rng.uniform(-0.6, 0.6)),
                    "scale": float(rng.uniform(0.9, 1.3)),
                    "state": states[(ci + k) % len(states)],
                    "hidden": 0.9 if k == 2 else 0.0,
                    "distance": float(rng.uniform(10, 90)),
                }
            )
        frame_entries = []
        base = np.clip(rng.normal(40 if not night else 15, 6, size=(H, W, 3)), 0, 255).astype(np.uint8)
        for t in range(frames):
            img = base.copy()
            lights = []
            for k, hd in enumerate(heads):
                s = hd["scale"] * (1 + 0.02 * t)
                box = _light_box(hd["u"] + hd["du"] * t, hd["v"] - 0.2 * t, s)
                box = [
                    float(np.clip(box[0], 0, W)),
                    float(np.clip(box[1], 0, H)),
                    float(np.clip(box[2], 0, W)),
                    float(np.clip(box[3], 0, H)),
                ]
                dark = hd["state"] != "off" and (t + k) % 4 == 3  # LED PWM missed by the exposure
                _draw_head(img, box, hd["state"], lit=not dark, hidden_frac=hd["hidden"])
                vis = 1.0 - hd["hidden"]
                lights.append(
                    {
                        "head_id": f"C/S_in/{k}#0",
                        "box": box,
                        "state": hd["state"],
                        "state6": _STATE6[hd["state"]],
                        "visibility": vis,
                        "distance_m": hd["distance"] - 0.8 * t,
                        "occluded": vis < 0.95,
                        "truncated": False,
                        "blurred": False,
                        "small": (box[2] - box[0]) < 7.0,
                        "flickered_dark": bool(dark),
                        "relevant": k == 0,
                        "arrow": "left" if k == 1 else "none",
                    }
                )
            name = f"frame_{t:06d}.jpg"
            cv2.imwrite(str(folder / name), cv2.cvtColor(img, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])
            frame_entries.append(
                {
                    "index": t,
                    "file": name,
                    "t_s": 20.0 + t / 15.0,
                    "ev": 0.0,
                    "gain_db": 0.0,
                    "exposure_s": 0.002,
                    "ego": {"x_m": 0.0, "y_m": -100.0 + t, "yaw_rad": 1.57, "speed_mps": 12.0},
                    "lights": lights,
                }
            )
        labels = {
            "clip_id": clip_id,
            "scene": "cross4",
            "seed": ci,
            "fps": 15.0,
            "width": W,
            "height": H,
            "conditions": {
                "time_of_day_h": 22.0 if night else 14.0,
                "night": night,
                "exposure_mode": "random_walk" if ci % 2 else "constant",
                "ev_mean": 0.0,
                "flicker": True,
                "glare": ci == 1,
                "overexposed": False,
                "weather": "clear",
            },
            "frames": frame_entries,
        }
        (folder / "labels.json").write_text(json.dumps(labels))
    if splits is None:
        n_val = max(1, n_clips // 6)
        splits = {
            "train": ids[: n_clips - 2 * n_val],
            "val": ids[n_clips - 2 * n_val : n_clips - n_val],
            "test": ids[n_clips - n_val :],
        }
    (root / "splits.json").write_text(json.dumps(splits))
    (root / "card.md").write_text("# synthetic test dataset\n")
    (root / "stats.json").write_text("{}")
    return root
