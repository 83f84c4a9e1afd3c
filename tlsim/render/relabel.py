"""Bring the state labels of an STLD dataset up to date without rendering it again.

Datasets written before blinking heads were labelled by what the camera sees
(:func:`tlsim.render.groundtruth.visible_state`) call every light of a ``blink`` clip ``off``,
lit flash or not. The frames themselves are unchanged, and each frame's simulation time is in
its labels, so the new labels follow from the old ones::

    python -m tlsim.render.relabel --data data/stld

Each rewritten ``labels.json`` is written atomically; ``stats.json`` and ``card.md`` are
recounted. Running it again changes nothing.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tlsim.errors import TlsimError


class RelabelError(TlsimError):
    """The dataset folder cannot be relabelled."""


def relabel_clip(labels: dict) -> int:
    """Relabel one clip's label dict in place -> the number of lights changed.

    Only ``blink`` clips change: every head of such a clip is driven with SUMO's ``o``, so an
    ``OFF`` light there is a flash, lit or dark according to its frame time.
    """
    from tlsim.render.groundtruth import state_labels, visible_state

    if labels.get("conditions", {}).get("signal_mode") != "blink":
        return 0
    changed = 0
    for frame in labels["frames"]:
        s4, s6 = state_labels(visible_state("o", float(frame["t_s"])))
        for light in frame["lights"]:
            if light["state6"] in ("OFF", "YELLOW") and (light["state"], light["state6"]) != (s4, s6):
                light["state"], light["state6"] = s4, s6
                changed += 1
    return changed


def relabel_dataset(root: str | Path) -> dict:
    """Relabel every clip of the dataset at ``root`` -> ``{"clips": n, "lights": n}`` changed."""
    from tlsim.fsutil import atomic_write_text
    from tlsim.render.dataset import card_generation, dataset_stats, write_card

    root = Path(root)
    splits_path = root / "splits.json"
    if not splits_path.is_file():
        raise RelabelError(f"{root}: no splits.json", "pass --data pointing at a dataset written by tlsim.render.dataset")
    splits = json.loads(splits_path.read_text(encoding="utf-8"))
    clips = lights = 0
    for cid in sorted({c for ids in splits.values() for c in ids}):
        path = root / "clips" / cid / "labels.json"
        try:
            labels = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as err:
            raise RelabelError(f"{path}: cannot be read ({err})", "regenerate that clip with tlsim.render.dataset") from None
        n = relabel_clip(labels)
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
    parser = argparse.ArgumentParser(prog="python -m tlsim.render.relabel", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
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
