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
import math
import multiprocessing as mp
import os
import shutil
import subprocess
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import cv2
import numpy as np

from tlsim import sumo_home
from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.routes import auto_ego_route
from tlsim.render.clips import ClipFrame, ClipSpec, render_clip
from tlsim.render.dataset_card import dataset_stats, write_card
from tlsim.render.plans import GRIDS, MIXES, ClipPlan, check_mix, plan_clip, plan_conditions, plan_occluders
from tlsim.render.rig import Rig, RigCamera, parse_cameras
from tlsim.scenes import Scene, load_scene
from tlsim.scenes.schema import EgoRoute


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


def render_one(
    out_dir: str,
    seed: int,
    index: int,
    frames: int,
    renderer: str = "auto",
    mix: str = "default",
    cameras: str = "wide",
) -> dict:
    """Render clip ``index`` into ``out_dir/clips/<id>`` (atomically); returns a status record.

    With a rig (``cameras``, as ``--cameras`` takes it), the first camera's stream goes to
    ``clips/<id>`` and each other camera's to ``clips/<id>-<camera>``: every stream is a clip of
    its own (its labels name the camera), and all are written or none. A plan whose scene gives
    no ego route, whose rendering fails or whose route ends within ``frames`` frames is redrawn
    as the next attempt, up to six.
    """
    out = Path(out_dir)
    rig = parse_cameras(cameras)
    clip_id = f"c{index:05d}"
    finals = {cam.name: out / "clips" / stream_id(clip_id, rig, cam.name) for cam in rig.cameras}
    if all((f / "labels.json").is_file() for f in finals.values()):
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
        tmps = {name: f.with_name(f".{f.name}.tmp{os.getpid()}") for name, f in finals.items()}
        for tmp in tmps.values():
            shutil.rmtree(tmp, ignore_errors=True)
            tmp.mkdir(parents=True)
        try:
            records = _write_frames(tmps, scene, hdmap, spec, renderer, rig)
        except TlsimError as err:
            last_error = str(err)
            _remove(tmps.values())
            continue
        if len(records[rig.cameras[0].name]) < frames:
            last_error = f"route ended after {len(records[rig.cameras[0].name])} frames"
            _remove(tmps.values())
            continue
        for cam in rig.cameras:
            labels = _clip_labels(finals[cam.name].name, plan, attempt, spec.ego, records[cam.name], cam)
            atomic_write_text(tmps[cam.name] / "labels.json", json.dumps(labels, separators=(",", ":")))
        for name, final in finals.items():
            shutil.rmtree(final, ignore_errors=True)
            os.replace(tmps[name], final)
        return {"clip": clip_id, "status": "written", "attempt": attempt}
    return {"clip": clip_id, "status": "failed", "error": last_error}


def stream_id(clip_id: str, rig: Rig, camera: str) -> str:
    """The clip id of one camera's stream: the clip's own for the rig's first camera, ``<id>-<camera>`` else."""
    return clip_id if camera == rig.cameras[0].name else f"{clip_id}-{camera}"


def _remove(folders) -> None:
    for f in folders:
        shutil.rmtree(f, ignore_errors=True)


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


def _write_frames(folders: dict, scene: Scene, hdmap: HDMap, spec: ClipSpec, renderer: str, rig: Rig) -> dict:
    """Render the clip's frames as JPEGs, each camera's into ``folders[camera]``; returns each
    camera's frame label records."""
    records: dict = {name: [] for name in folders}
    single = len(rig) == 1 and rig.cameras[0].name == "wide"
    clip = render_clip(scene, hdmap, spec, renderer=renderer, rig=None if single else rig)
    for k, cf in enumerate(clip):
        views = cf.views or {"wide": cf.frame}
        for name, frame in views.items():
            file = f"frame_{k:06d}.jpg"
            cv2.imwrite(
                str(folders[name] / file), cv2.cvtColor(frame.image, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 95]
            )
            records[name].append(_frame_record(k, file, cf, frame))
    return records


def _frame_record(k: int, name: str, cf: ClipFrame, frame) -> dict:
    """One frame's labels: time [s], exposure (EV, gain [dB], time [s]), ego pose [m, rad, m/s], lights."""
    e = frame.exposure
    return {
        "index": k,
        "file": name,
        "t_s": round(frame.t_s, 3),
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
        "lights": [l.to_json() for l in frame.lights],
    }


def _clip_labels(
    clip_id: str, plan: ClipPlan, attempt: int, ego: EgoRoute, records: list[dict], camera: RigCamera
) -> dict:
    """The clip's ``labels.json``: camera, the conditions Table I counts, the plan as provenance, the frames."""
    night = plan.time_of_day_h < 5.5 or plan.time_of_day_h > 19.2
    k = camera.camera.intrinsics
    return {
        "clip_id": clip_id,
        "scene": plan.scene,
        "seed": plan.seed,
        "fps": 15.0,
        "width": k.width_px,
        "height": k.height_px,
        "camera": camera.name,
        "hfov_deg": round(math.degrees(k.hfov_rad), 4),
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


def plan_splits(clip_ids: list[str], seed: int, train_only: bool = False) -> dict:
    """70/10/20 train/val/test by clip (seeded), or every clip in train when ``train_only``."""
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
    old = {"cameras": ["wide"], **old}  # a folder written before the rig existed holds the wide camera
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
    cameras: str = "wide",
) -> dict:
    """Render (or resume) the dataset; returns the statistics.

    ``cameras`` (as ``--cameras`` takes it: ``wide``, ``rig``, ``wide,tele``): every camera's
    stream of a clip is a clip of its own (:func:`render_one`), in the split of its clip.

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
    rig = parse_cameras(cameras)
    identity = {"seed": seed, "frames_per_clip": frames, "mix": mix, "train_only": bool(train_only)}
    check_identity(out_path, {**identity, "cameras": list(rig.names)})
    t0 = time.time()
    indices = list(range(clips))
    if only_split is not None:
        wanted = set(plan_splits([f"c{i:05d}" for i in indices], seed, train_only)[only_split])
        indices = [i for i in indices if f"c{i:05d}" in wanted]
    jobs = [(str(out_path), seed, i, frames, renderer, mix, ",".join(rig.names)) for i in indices]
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
        splits = plan_splits(done, seed, train_only)
    else:
        # the other splits' clips are not on disk: list none of them, so no reader expects them
        splits = {s: (done if s == only_split else []) for s in ("train", "val", "test")}
    splits = {s: sorted(stream_id(c, rig, n) for c in ids for n in rig.names) for s, ids in splits.items()}
    atomic_write_text(out_path / "splits.json", json.dumps(splits, indent=0))
    stats = dataset_stats(out_path, splits)
    cmd = f"python -m tlsim.render.dataset --out {out} --clips {clips} --frames-per-clip {frames} --seed {seed}"
    cmd += (f" --mix {mix}" if mix != "default" else "") + (" --train-only" if train_only else "")
    cmd += f" --only-split {only_split}" if only_split is not None else ""
    cmd += f" --cameras {cameras}" if rig.names != ("wide",) else ""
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
    parser.add_argument(
        "--cameras",
        default="wide",
        help="wide (the one 40 deg camera), rig (wide + 16 deg telephoto) or a list such as wide,tele: "
        "each camera's stream of a clip is written as a clip of its own (<id>-<camera> beyond the first)",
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
            args.cameras,
        )
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for split, s in stats.items():
        print(f"{split}: {s['clips']} clips, {s['frames']} frames, {s['lights']} lights, states {s['states']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
