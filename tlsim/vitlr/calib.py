"""The INT8 calibration set: 100 training frames, stratified over conditions and distances.

    python -m tlsim.vitlr.calib --data data/stld --out models/calib [--clips 20] [--window 5] [--seed 0]

It picks ``--clips`` training clips, round-robin over the clip conditions (night, dusk, glare,
over-/under-exposure, flicker, rain, blinking or dark signals, plain day), preferring clips
whose lights span near and far, and copies ``--window`` consecutive frames of each (the
window with the most labelled lights), so the temporal head is calibrated on real frame
sequences and the backbone on ``clips x window`` frames. The JPEG files are copied as they
are, with ``manifest.json`` recording where each came from. The folder is small (about
5 MB) and committed, so the rknn backend builds on a machine without the dataset.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

import numpy as np

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.vitlr.data import read_clips

CONDITION_KEYS = ("night", "dusk", "glare", "overexposed", "underexposed", "flicker")
MANIFEST = "manifest.json"


def clip_group(conditions: dict) -> str:
    """A clip's condition group for stratification."""
    for key in CONDITION_KEYS:
        if conditions.get(key):
            return key
    if conditions.get("weather", "clear") != "clear":
        return "rain"
    if conditions.get("signal_mode", "normal") != "normal":
        return "signal_" + str(conditions["signal_mode"])
    return "day"


def select(clips, n_clips: int, window: int, seed: int) -> list[tuple[object, int]]:
    """(clip, first frame index) of each calibration window."""
    rng = np.random.default_rng(seed)
    groups: dict[str, list] = {}
    for clip in clips:
        if len(clip.frames) >= window:
            groups.setdefault(clip_group(clip.conditions), []).append(clip)
    for members in groups.values():
        rng.shuffle(members)
        # Clips whose lights span the widest distance range first: near and far in one window.
        members.sort(key=lambda c: -_distance_span(c))
    order = sorted(groups)
    picked: list[tuple[object, int]] = []
    while len(picked) < n_clips and any(groups.values()):
        for g in order:
            if groups[g] and len(picked) < n_clips:
                clip = groups[g].pop(0)
                counts = [len(f) for f in clip.frames]
                starts = range(len(clip.frames) - window + 1)
                picked.append((clip, max(starts, key=lambda s: (sum(counts[s : s + window]), -s))))
    return picked


def _distance_span(clip) -> float:
    d = np.concatenate([f.distance_m for f in clip.frames if len(f)] or [np.zeros(0)])
    d = d[np.isfinite(d)]
    return float(d.max() - d.min()) if d.size else 0.0


def write_calibration(
    data: str, out: str, n_clips: int = 20, window: int = 5, seed: int = 0, data_format: str = "stld"
) -> dict:
    """Copy the calibration frames into ``out`` and write its manifest; returns the manifest."""
    clips = read_clips(data, "train", data_format)
    if not clips:
        raise TlsimError(
            f"{data} has no training clips", "generate the dataset: python -m tlsim.render.dataset --out data/stld"
        )
    picked = select(clips, n_clips, window, seed)
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    windows = []
    for w, (clip, start) in enumerate(picked):
        files = []
        for k in range(start, start + window):
            src = Path(clip.frames[k].path)
            name = f"w{w:02d}_f{k - start}{src.suffix}"
            shutil.copyfile(src, out_dir / name)
            files.append(name)
        windows.append(
            {
                "files": files,
                "clip": clip.clip_id,
                "first_frame": start,
                "group": clip_group(clip.conditions),
                "distances_m": sorted(
                    {
                        round(float(d))
                        for f in clip.frames[start : start + window]
                        for d in f.distance_m
                        if np.isfinite(d)
                    }
                ),
            }
        )
    manifest = {
        "source": str(data),
        "split": "train",
        "seed": seed,
        "window": window,
        "windows": windows,
        "command": "python -m tlsim.vitlr.calib " + " ".join(sys.argv[1:]) if sys.argv[1:] else "",
    }
    atomic_write_text(out_dir / MANIFEST, json.dumps(manifest, indent=1) + "\n")
    return manifest


def load_calibration(folder: str | Path) -> list[list[Path]]:
    """The calibration windows: a list of consecutive-frame file lists."""
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise TlsimError(
            f"no INT8 calibration set at {folder}",
            "write it: python -m tlsim.vitlr.calib --data data/stld --out models/calib",
        )
    manifest = json.loads(path.read_text(encoding="utf-8"))
    windows = [[folder / f for f in w["files"]] for w in manifest["windows"]]
    missing = [p for w in windows for p in w if not p.is_file()]
    if missing:
        raise TlsimError(
            f"calibration frame {missing[0]} is missing", "rewrite the set with python -m tlsim.vitlr.calib"
        )
    return windows


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m tlsim.vitlr.calib", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--data", default="data/stld", help="dataset folder (default data/stld)")
    p.add_argument("--data-format", default="stld", choices=("stld", "dtld"))
    p.add_argument("--out", default="models/calib", help="output folder (default models/calib)")
    p.add_argument("--clips", type=int, default=20, help="clips (default 20)")
    p.add_argument("--window", type=int, default=5, help="consecutive frames per clip (default 5, the largest n)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    try:
        m = write_calibration(args.data, args.out, args.clips, args.window, args.seed, args.data_format)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    groups = sorted({w["group"] for w in m["windows"]})
    print(f"{len(m['windows'])} windows x {m['window']} frames -> {args.out} (groups: {', '.join(groups)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
