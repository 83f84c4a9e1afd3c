"""Bring the state labels of an STLD dataset up to date without rendering it again.

Two label changes came after datasets had been written; the frames are unchanged by both,
so the new labels follow from what the old ones hold::

    python -m tlsim.render.relabel --data data/stld

1. Datasets written before blinking heads were labelled by what the camera sees
   (:func:`tlsim.render.groundtruth.visible_state`) call every light of a ``blink`` clip ``off``,
   lit flash or not. Each frame's simulation time is in its labels, so the flash phase is known.
2. Datasets written before ``lamps_in_view`` / ``state_seen`` lack them. Each frame's ego pose
   and each light's head id are in its labels, so the lamps are projected again with the
   scene's geometry and the dataset's camera (:func:`tlsim.render.groundtruth.lamps_in_view`).

Each rewritten ``labels.json`` is written atomically; ``stats.json`` and ``card.md`` are
recounted. Running it again changes nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.hdmap.map import HDMap
from tlsim.render import groundtruth as gt
from tlsim.render.camera import Camera
from tlsim.render.clips import ego_camera_pose
from tlsim.render.dataset import grid_net
from tlsim.render.dataset_card import card_generation, dataset_stats, write_card
from tlsim.render.world import head_lamps
from tlsim.scenes import load_scene
from tlsim.scenes.schema import EgoDims
from tlsim.signals import SignalState


class RelabelError(TlsimError):
    """The dataset folder cannot be relabelled."""


def relabel_clip(labels: dict) -> None:
    """Relabel the blink states of one clip's label dict, in place.

    Only ``blink`` clips change: every head of such a clip is driven with SUMO's ``o``, so an
    ``OFF`` light there is a flash, lit or dark according to its frame time.
    """
    if labels.get("conditions", {}).get("signal_mode") != "blink":
        return
    for frame in labels["frames"]:
        s4, s6 = gt.state_labels(gt.visible_state("o", float(frame["t_s"])))
        for light in frame["lights"]:
            if light["state6"] in ("OFF", "YELLOW"):
                light["state"], light["state6"] = s4, s6


def relabel_lamps(labels: dict, heads: dict, camera, ego_length_m: float) -> None:
    """Write ``lamps_in_view`` and ``state_seen`` of every light of one clip's label dict, in place.

    Args:
        heads: head id -> :class:`tlsim.hdmap.model.SignalHead` of the clip's scene.
        camera: the :class:`tlsim.render.camera.Camera` the clip was rendered with.
        ego_length_m: the ego's length [m]; labels hold its front-bumper position.
    """
    for frame in labels["frames"]:
        ego = frame["ego"]
        pose = ego_camera_pose(float(ego["x_m"]), float(ego["y_m"]), float(ego["yaw_rad"]), ego_length_m)
        for light in frame["lights"]:
            head = heads.get(light["head_id"])
            if head is None:
                raise RelabelError(
                    f"clip {labels.get('clip_id')}: head {light['head_id']} is not in scene {labels.get('scene')}",
                    "regenerate that clip with tlsim.render.dataset",
                )
            in_view = gt.lamps_in_view(camera, pose, [lamp.center for lamp in head_lamps(head)])
            light["lamps_in_view"] = list(in_view)
            light["state_seen"] = gt.state_seen(SignalState[light["state6"]], in_view)


class _SceneHeads:
    """Head id -> head per scene name of a dataset, each scene loaded once."""

    def __init__(self, root: Path) -> None:
        self.root, self._heads = root, {}

    def __call__(self, scene: str) -> dict:
        if scene not in self._heads:
            spec = grid_net(int(scene[4:]), self.root / "_nets") if scene.startswith("grid") else scene
            self._heads[scene] = {h.id: h for h in HDMap.from_scene(load_scene(spec)).heads}
        return self._heads[scene]


def relabel_dataset(root: str | Path) -> dict:
    """Relabel every clip of the dataset at ``root`` -> ``{"clips": n, "lights": n}`` changed."""
    root = Path(root)
    splits_path = root / "splits.json"
    if not splits_path.is_file():
        raise RelabelError(
            f"{root}: no splits.json", "pass --data pointing at a dataset written by tlsim.render.dataset"
        )
    splits = json.loads(splits_path.read_text(encoding="utf-8"))
    # tlsim.render.dataset renders with the default camera and ego size.
    camera, ego_length_m, scene_heads = Camera(), EgoDims().length_m, _SceneHeads(root)
    clips = lights = 0
    for cid in sorted({c for ids in splits.values() for c in ids}):
        path = root / "clips" / cid / "labels.json"
        try:
            labels = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as err:
            raise RelabelError(
                f"{path}: cannot be read ({err})", "regenerate that clip with tlsim.render.dataset"
            ) from None
        # Counted against a snapshot, so a light both passes change counts once.
        before = [dict(light) for frame in labels.get("frames", []) for light in frame.get("lights", [])]
        try:
            relabel_clip(labels)
            relabel_lamps(labels, scene_heads(str(labels["scene"])), camera, ego_length_m)
            n = sum(a != b for a, b in zip(before, (l for f in labels["frames"] for l in f["lights"])))
        except (KeyError, TypeError, ValueError) as err:
            raise RelabelError(
                f"{path}: malformed labels ({type(err).__name__}: {err})",
                "regenerate that clip with tlsim.render.dataset",
            ) from None
        if n:
            atomic_write_text(path, json.dumps(labels, separators=(",", ":")))
            clips += 1
            lights += n
    if clips:
        # Keep the card's generation line (command and time); only the counts change.
        card = root / "card.md"
        found = card_generation(card.read_text(encoding="utf-8")) if card.is_file() else None
        command, seconds = found or ("python -m tlsim.render.dataset", 0.0)
        write_card(root, dataset_stats(root, splits), command, seconds, [])
    return {"clips": clips, "lights": lights}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tlsim.render.relabel", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--data", default="data/stld", help="dataset folder (default data/stld)")
    args = parser.parse_args(argv)
    try:
        done = relabel_dataset(args.data)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"{args.data}: {done['lights']} lights relabelled in {done['clips']} clips")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
