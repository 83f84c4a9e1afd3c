"""``python -m tlsim.render.dataset --out data/stld --clips N --frames-per-clip 30 --seed 0``: the synthetic dataset.

Each clip is a 15 Hz video of the ego approaching a signal, procedurally varied from the
seed: scene (cross4, tjunction, corridor, netgenerate grids), ego lane and start distance,
signal timing (traffic warm-up), signal outages and blinking, occluders, exposure, time of day,
weather, sun glare, LED flicker, JPEG and traffic density.

Layout (DTLD-like labels, one JSON per clip)::

    OUT/splits.json                 {"train": [...], "val": [...], "test": [...]}  (70/10/20 by clip)
    OUT/card.md, OUT/stats.json     the paper's Table I statistics, per distance bin and condition
    OUT/clips/<id>/frame_000000.jpg ...
    OUT/clips/<id>/labels.json

Clips are written to a temp folder and renamed when complete, so an interrupted run resumes
where it stopped; the same seed gives the same dataset. What each clip varies, and how it is
drawn from the seed, is :mod:`tlsim.render.plans`.

Extra training data (``--mix near-rare --train-only``): clips drawn with more near approaches
and more dark and blinking signals (the rarest near-light states), every clip in the train
split, for ``python -m tlsim.vitlr.train --extra-data``. The evaluation splits stay those of
the main dataset. ``OUT/dataset.json`` records seed, mix and split mode; a resumed run with other
values is refused.

One split alone (``--only-split val``): the clips the full run would put in that split, with the
same ids and per-clip seeds (so the same frames and labels), e.g. the 80 val clips of the default
800 in 3.4 min for ``python -m tlsim.vitlr.calibrate``. Its ``splits.json`` lists only them; a
later full run into the same folder resumes from them and writes the complete one.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import re
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path
from typing import Optional

import cv2
import numpy as np

from tlsim import sumo_home
from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.routes import auto_ego_route
from tlsim.render.clips import ClipFrame, ClipSpec, render_clip
from tlsim.render.plans import GRIDS, MIXES, ClipPlan, check_mix, plan_clip, plan_conditions, plan_occluders
from tlsim.scenes import Scene, load_scene
from tlsim.scenes.schema import EgoRoute

DISTANCE_BINS = ((0, 20), (20, 50), (50, 100), (100, 1e9))


def grid_net(index: int, folder: Path) -> Path:
    """Build (once) netgenerate grid variant ``index`` under ``folder``."""
    number, length, lanes = GRIDS[index]
    out = folder / f"grid{index}.net.xml"
    if out.is_file():
        return out
    folder.mkdir(parents=True, exist_ok=True)
    tmp = folder / f".grid{index}.{os.getpid()}.net.xml"
    subprocess.run(
        [
            str(sumo_home.binary("netgenerate")),
            "--grid",
            "--grid.number",
            str(number),
            "--grid.length",
            str(length),
            "--default.lanenumber",
            str(lanes),
            "--default.speed",
            "13.89",
            "--default-junction-type",
            "traffic_light",
            "--grid.attach-length",
            "150",
            "--tls.yellow.time",
            "3",
            "--no-turnarounds",
            "true",
            "--output-file",
            str(tmp),
        ],
        check=True,
        capture_output=True,
        env=sumo_home.environment(),
    )
    atomic_write_bytes(out, tmp.read_bytes())
    tmp.unlink()
    return out


def render_one(out_dir: str, seed: int, index: int, frames: int, renderer: str = "auto", mix: str = "default") -> dict:
    """Render clip ``index`` into ``out_dir/clips/<id>`` (atomically); returns a status record.

    A plan whose scene gives no ego route, whose rendering fails or whose route ends within
    ``frames`` frames is redrawn as the next attempt, up to six.
    """
    out = Path(out_dir)
    clip_id = f"c{index:05d}"
    final = out / "clips" / clip_id
    if (final / "labels.json").is_file():
        return {"clip": clip_id, "status": "exists"}
    last_error = ""
    for attempt in range(6):
        plan = plan_clip(seed, index, attempt, mix)
        try:
            scene, hdmap, ego = _scene_and_route(plan, out / "_nets")
        except TlsimError as err:
            last_error = str(err)
            continue
        spec = _clip_spec(plan, scene, hdmap, ego, frames)
        tmp = out / "clips" / f".{clip_id}.tmp{os.getpid()}"
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        try:
            records = _write_frames(tmp, scene, hdmap, spec, renderer)
        except TlsimError as err:
            last_error = str(err)
            shutil.rmtree(tmp, ignore_errors=True)
            continue
        if len(records) < frames:
            last_error = f"route ended after {len(records)} frames"
            shutil.rmtree(tmp, ignore_errors=True)
            continue
        labels = _clip_labels(clip_id, plan, attempt, spec.ego, records)
        atomic_write_text(tmp / "labels.json", json.dumps(labels, separators=(",", ":")))
        shutil.rmtree(final, ignore_errors=True)
        os.replace(tmp, final)
        return {"clip": clip_id, "status": "written", "attempt": attempt}
    return {"clip": clip_id, "status": "failed", "error": last_error}


def _scene_and_route(plan: ClipPlan, nets: Path) -> tuple[Scene, HDMap, EgoRoute]:
    """The plan's scene (a grid variant built under ``nets`` once), its map and an ego route.

    Raises:
        TlsimError: the scene does not load or has no route of the plan's approach length.
    """
    scene = load_scene(grid_net(int(plan.scene[4:]), nets)) if plan.scene.startswith("grid") else load_scene(plan.scene)
    hdmap = HDMap.from_scene(scene)
    ego = auto_ego_route(hdmap, plan.seed, approach_m=plan.approach_m, depart_s=plan.warmup_s)
    return scene, hdmap, ego


def _clip_spec(plan: ClipPlan, scene: Scene, hdmap: HDMap, ego: EgoRoute, frames: int) -> ClipSpec:
    """What :func:`render_clip` renders for the plan; the plan's departure speed [m/s] only ever lowers the route's."""
    ego = replace(ego, depart_speed_mps=min(ego.depart_speed_mps, plan.depart_speed_mps))
    heading = hdmap.lanes[ego.start_lane].heading_at_end()
    return ClipSpec(
        seed=plan.seed,
        ego=ego,
        conditions=plan_conditions(plan, heading),
        occluders=tuple(scene.spec.occluders) + plan_occluders(plan, hdmap, ego),
        frames=frames,
        skip_frames=plan.skip_frames,
        signal_mode=plan.signal_mode,
        traffic_scale=plan.traffic_scale,
    )


def _write_frames(folder: Path, scene: Scene, hdmap: HDMap, spec: ClipSpec, renderer: str) -> list[dict]:
    """Render the clip's frames as JPEGs into ``folder``; returns each frame's label record."""
    records = []
    for k, cf in enumerate(render_clip(scene, hdmap, spec, renderer=renderer)):
        name = f"frame_{k:06d}.jpg"
        cv2.imwrite(str(folder / name), cv2.cvtColor(cf.frame.image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95])
        records.append(_frame_record(k, name, cf))
    return records


def _frame_record(k: int, name: str, cf: ClipFrame) -> dict:
    """One frame's labels: time [s], exposure (EV, gain [dB], time [s]), ego pose [m, rad, m/s], lights."""
    e = cf.frame.exposure
    return {
        "index": k,
        "file": name,
        "t_s": round(cf.frame.t_s, 3),
        "ev": round(e.ev_target, 3),
        "gain_db": round(e.gain_db, 2),
        "exposure_s": round(e.exposure_s, 6),
        "ego": {
            "x_m": round(cf.ego_xy[0], 3),
            "y_m": round(cf.ego_xy[1], 3),
            "yaw_rad": round(cf.ego_yaw_rad, 5),
            "speed_mps": round(cf.ego_speed_mps, 3),
        },
        "stop_distance_m": None if cf.stop_distance_m is None else round(cf.stop_distance_m, 2),
        "lights": [l.to_json() for l in cf.frame.lights],
    }


def _clip_labels(clip_id: str, plan: ClipPlan, attempt: int, ego: EgoRoute, records: list[dict]) -> dict:
    """The clip's ``labels.json``: camera, the conditions Table I counts, the plan as provenance, the frames."""
    night = plan.time_of_day_h < 5.5 or plan.time_of_day_h > 19.2
    return {
        "clip_id": clip_id,
        "scene": plan.scene,
        "seed": plan.seed,
        "fps": 15.0,
        "width": 640,
        "height": 384,
        "conditions": {
            "time_of_day_h": round(plan.time_of_day_h, 2),
            "night": night,
            "dusk": (not night) and not (7.0 <= plan.time_of_day_h <= 17.0),
            "exposure_mode": plan.exposure_mode,
            "ev_mean": round(plan.ev_mean, 2),
            "flicker": plan.flicker,
            "glare": plan.glare,
            "overexposed": plan.ev_mean >= 1.5,
            "underexposed": plan.ev_mean <= -1.5,
            "weather": plan.weather,
            "signal_mode": plan.signal_mode,
            "jpeg_quality": plan.jpeg_quality,
        },
        "plan": asdict(plan),
        "attempt": attempt,
        "ego_route": {"start_lane": ego.start_lane, "end_edge": ego.end_edge},
        "frames": records,
    }


def _worker(args):
    return render_one(*args)


def write_splits(out: Path, clip_ids: list[str], seed: int, train_only: bool = False) -> dict:
    """70/10/20 train/val/test by clip (seeded), or every clip in train when ``train_only``."""
    splits = plan_splits(clip_ids, seed, train_only)
    atomic_write_text(out / "splits.json", json.dumps(splits, indent=0))
    return splits


def plan_splits(clip_ids: list[str], seed: int, train_only: bool = False) -> dict:
    """The split lists :func:`write_splits` writes for ``clip_ids``, without writing them."""
    rng = np.random.default_rng(seed)
    ids = sorted(clip_ids)
    order = rng.permutation(len(ids))
    n = len(ids)
    n_train, n_val = (n, 0) if train_only else (int(round(0.7 * n)), int(round(0.1 * n)))
    splits = {
        "train": sorted(ids[i] for i in order[:n_train]),
        "val": sorted(ids[i] for i in order[n_train : n_train + n_val]),
        "test": sorted(ids[i] for i in order[n_train + n_val :]),
    }
    return splits


#: The per-light boolean flags the labels store and Table I counts.
_LIGHT_FLAGS = ("occluded", "truncated", "blurred", "small", "flickered_dark", "relevant")


def dataset_stats(out: Path, splits: dict, min_visibility: float = 0.2) -> dict:
    """Table I statistics per split: clips, frames, lights and states; per distance bin and condition."""
    stats = {}
    for split, ids in splits.items():
        s = {
            "clips": len(ids),
            "frames": 0,
            "lights": 0,
            "states": {"red": 0, "yellow": 0, "green": 0, "off": 0},
            "distance": {f"{a}-{b if b < 1e8 else 'inf'}": 0 for a, b in DISTANCE_BINS},
            "conditions": {
                "day": 0,
                "dusk": 0,
                "night": 0,
                "glare": 0,
                "overexposed": 0,
                "underexposed": 0,
                "flicker": 0,
                "rain": 0,
                "signal_off": 0,
                "signal_blink": 0,
            },
            "flags": {**{flag: 0 for flag in _LIGHT_FLAGS}, "state_unseen": 0},
        }
        for cid in ids:
            labels = json.loads((out / "clips" / cid / "labels.json").read_text())
            c = labels["conditions"]
            s["frames"] += len(labels["frames"])
            s["conditions"]["night" if c["night"] else "dusk" if c["dusk"] else "day"] += 1
            for key in ("glare", "overexposed", "underexposed", "flicker"):
                s["conditions"][key] += int(bool(c[key]))
            s["conditions"]["rain"] += int(c["weather"] == "rain")
            s["conditions"]["signal_off"] += int(c["signal_mode"] == "off")
            s["conditions"]["signal_blink"] += int(c["signal_mode"] == "blink")
            for fr in labels["frames"]:
                for light in fr["lights"]:
                    if light["visibility"] < min_visibility:
                        continue
                    s["lights"] += 1
                    s["states"][light["state"]] += 1
                    for a, b in DISTANCE_BINS:
                        if a <= light["distance_m"] < b:
                            s["distance"][f"{a}-{b if b < 1e8 else 'inf'}"] += 1
                    for flag in _LIGHT_FLAGS:
                        s["flags"][flag] += int(bool(light[flag]))
                    # an ignore region for the reader; labels written before the field have none
                    s["flags"]["state_unseen"] += int(not light.get("state_seen", True))
        stats[split] = s
    return stats


_GENERATED = "Generated by `{command}` in {minutes:.1f} min on this machine."
_GENERATED_RE = re.compile(r"Generated by `([^`]+)` in ([0-9.]+) min on this machine\.")


def card_generation(card_text: str) -> Optional[tuple[str, float]]:
    """The (command, seconds) of a card written by :func:`write_card`, or None when it has none."""
    m = _GENERATED_RE.search(card_text)
    return (m.group(1), float(m.group(2)) * 60.0) if m else None


def write_card(out: Path, stats: dict, command: str, seconds: float, failed: list) -> None:
    lines = [
        "# Synthetic traffic-light video dataset (STLD)",
        "",
        _GENERATED.format(command=command, minutes=seconds / 60),
        "",
        "Lights count instances with visibility >= 0.2 (the training target threshold).",
        "",
        "## Table I: clips, frames, lights and states per split",
        "",
        "| split | clips | frames | lights | red | yellow | green | off |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for split, s in stats.items():
        st = s["states"]
        lines.append(
            f"| {split} | {s['clips']} | {s['frames']} | {s['lights']} | {st['red']} | {st['yellow']} | {st['green']} | {st['off']} |"
        )
    bins = list(next(iter(stats.values()))["distance"])
    lines += [
        "",
        "## Lights per distance bin [m]",
        "",
        "| split | " + " | ".join(bins) + " |",
        "|" + " --- |" * (len(bins) + 1),
    ]
    for split, s in stats.items():
        lines.append(f"| {split} | " + " | ".join(str(s["distance"][b]) for b in bins) + " |")
    conds = list(next(iter(stats.values()))["conditions"])
    lines += [
        "",
        "## Clips per condition",
        "",
        "| split | " + " | ".join(conds) + " |",
        "|" + " --- |" * (len(conds) + 1),
    ]
    for split, s in stats.items():
        lines.append(f"| {split} | " + " | ".join(str(s["conditions"][c]) for c in conds) + " |")
    flags = list(next(iter(stats.values()))["flags"])
    lines += [
        "",
        "## Light instances per flag",
        "",
        "| split | " + " | ".join(flags) + " |",
        "|" + " --- |" * (len(flags) + 1),
    ]
    for split, s in stats.items():
        lines.append(f"| {split} | " + " | ".join(str(s["flags"][f]) for f in flags) + " |")
    if failed:
        lines += ["", f"{len(failed)} clip indices could not be rendered after retries: {', '.join(failed[:20])}"]
    atomic_write_text(out / "card.md", "\n".join(lines) + "\n")
    atomic_write_text(out / "stats.json", json.dumps(stats, indent=1))


def check_identity(out: Path, identity: dict) -> None:
    """Refuse to resume into ``out`` when its ``dataset.json`` (seed, mix, split mode, frames per
    clip) differs from ``identity``; write it when absent. A folder of clips without the file
    (written before it existed) counts as the default mix and splits."""
    path = out / "dataset.json"
    if path.is_file():
        try:
            old = json.loads(path.read_text())
        except (OSError, ValueError) as err:
            raise TlsimError(
                f"{path} is unreadable ({err})", "delete it if the folder holds this dataset, or use another --out"
            ) from None
    elif any((out / "clips").glob("c*")):
        old = {
            "seed": identity["seed"],
            "frames_per_clip": identity["frames_per_clip"],
            "mix": "default",
            "train_only": False,
        }
    else:
        old = identity
    changed = [k for k in identity if old.get(k) != identity[k]]
    if changed:
        k = changed[0]
        raise TlsimError(
            f"{out} holds a dataset with {k.replace('_', '-')} {old.get(k)!r}, not {identity[k]!r}",
            "pass the same flags to resume it, or another --out",
        )
    atomic_write_text(path, json.dumps(identity, indent=1) + "\n")


def generate(
    out: str,
    clips: int,
    frames: int,
    seed: int,
    workers: int = 2,
    renderer: str = "auto",
    mix: str = "default",
    train_only: bool = False,
    only_split: str | None = None,
) -> dict:
    """Render (or resume) the dataset; returns the statistics.

    ``only_split`` (train, val or test): render only the clips the full run would put in that
    split, with the same ids and per-clip seeds (so the same pixels and labels), and write a
    ``splits.json`` holding only that split. The split is computed as if every one of the
    ``clips`` indices renders; :func:`render_one` redraws a failing plan up to six times, so a
    clip that fails for good (the full run's card lists them) would shift it. A later full run
    into the same folder resumes from these clips and rewrites ``splits.json`` complete.
    """
    check_mix(mix)
    if only_split is not None and only_split not in ("train", "val", "test"):
        raise TlsimError(f"--only-split {only_split!r} is not a split", "pass train, val or test")
    out_path = Path(out)
    (out_path / "clips").mkdir(parents=True, exist_ok=True)
    check_identity(out_path, {"seed": seed, "frames_per_clip": frames, "mix": mix, "train_only": bool(train_only)})
    t0 = time.time()
    indices = list(range(clips))
    if only_split is not None:
        wanted = set(plan_splits([f"c{i:05d}" for i in indices], seed, train_only)[only_split])
        indices = [i for i in indices if f"c{i:05d}" in wanted]
    jobs = [(str(out_path), seed, i, frames, renderer, mix) for i in indices]
    results = []
    try:
        from tqdm import tqdm  # lazy: an optional progress bar, wanted only by a dataset run
    except ImportError:  # pragma: no cover
        tqdm = None
    if workers > 1:
        ctx = mp.get_context("spawn")  # libsumo and pybullet want fresh processes
        with ctx.Pool(workers, maxtasksperchild=20) as pool:
            it = pool.imap_unordered(_worker, jobs)
            for r in tqdm(it, total=len(jobs), desc="clips", file=sys.stderr) if tqdm else it:
                results.append(r)
    else:
        for job in tqdm(jobs, desc="clips", file=sys.stderr) if tqdm else jobs:
            results.append(_worker(job))
    failed = sorted(r["clip"] for r in results if r["status"] == "failed")
    done = sorted(r["clip"] for r in results if r["status"] != "failed")
    if only_split is None:
        splits = write_splits(out_path, done, seed, train_only)
    else:
        # the other splits' clips are not on disk: list none of them, so no reader expects them
        splits = {s: (done if s == only_split else []) for s in ("train", "val", "test")}
        atomic_write_text(out_path / "splits.json", json.dumps(splits, indent=0))
    stats = dataset_stats(out_path, splits)
    cmd = f"python -m tlsim.render.dataset --out {out} --clips {clips} --frames-per-clip {frames} --seed {seed}"
    cmd += (f" --mix {mix}" if mix != "default" else "") + (" --train-only" if train_only else "")
    cmd += f" --only-split {only_split}" if only_split is not None else ""
    write_card(out_path, stats, cmd, time.time() - t0, failed)
    return stats


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tlsim.render.dataset", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", default="data/stld")
    parser.add_argument("--clips", type=int, default=800)
    parser.add_argument("--frames-per-clip", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=max(1, min(2, os.cpu_count() or 1)))
    parser.add_argument("--renderer", choices=["auto", "egl", "tiny"], default="auto")
    parser.add_argument(
        "--mix",
        choices=MIXES,
        default="default",
        help="plan distribution: default, or near-rare (more near approaches, dark and blinking signals)",
    )
    parser.add_argument(
        "--train-only",
        action="store_true",
        help="put every clip in the train split (extra training data for train --extra-data)",
    )
    parser.add_argument(
        "--only-split",
        choices=("train", "val", "test"),
        default=None,
        help="render only the clips the full run puts in this split (same ids, seeds and pixels); "
        "splits.json then lists only them",
    )
    args = parser.parse_args(argv)
    try:
        if args.clips < 1 or args.frames_per_clip < 1:
            raise TlsimError("--clips and --frames-per-clip must be >= 1", "pass positive counts")
        stats = generate(
            args.out,
            args.clips,
            args.frames_per_clip,
            args.seed,
            args.workers,
            args.renderer,
            args.mix,
            args.train_only,
            args.only_split,
        )
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for split, s in stats.items():
        print(f"{split}: {s['clips']} clips, {s['frames']} frames, {s['lights']} lights, states {s['states']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
