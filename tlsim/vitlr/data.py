"""Datasets for ViTLR: the STLD format our renderer writes, DTLD v2 JSON, and the target policy.

STLD (``--data-format stld``, written by ``tlsim.render.dataset``)::

    <root>/splits.json                {"train": [clip_id, ...], "val": [...], "test": [...]}
    <root>/clips/<clip_id>/frame_000000.jpg ...   consecutive RGB frames (15 Hz)
    <root>/clips/<clip_id>/labels.json            {"clip_id", "width", "height", "fps",
        "conditions": {...}, "frames": [{"index", "file", "lights": [{"box": [u0, v0, u1, v1],
        "state", "state6", "visibility", "distance_m", "occluded", "truncated", "blurred",
        "small", "flickered_dark", "relevant", "arrow", ...}]}]}

DTLD v2 (``--data-format dtld``; Fregin et al. 2018, label files ``DTLD_labels_v2.0/*.json``
as parsed by ``dtld_parsing``)::

    {"images": [{"image_path": ".../<City>/<Route>/<Sequence>/<name>_k0.tiff",
                 "disparity_image_path": "...", "time_stamp": 1429260613.63,
                 "labels": [{"x": 1024, "y": 300, "w": 12, "h": 30, "unique_id": 1, "track_id": "...",
                             "attributes": {"direction": "front", "occlusion": "not_occluded",
                                            "relevance": "relevant", "orientation": "vertical",
                                            "aspects": "three_aspects", "state": "red",
                                            "pictogram": "circle", "reflection": "not_reflected"}}]}]}

``<root>`` is a folder holding one or more such JSON files (found recursively) or one file.
Images are found at ``image_path`` or, when that does not exist (the dataset moved), at
``<root>/<City>/<Route>/<Sequence>/<name>``. ``.tiff`` images are DTLD's 12-bit Bayer (GB)
raw: debayered and shifted right by 4 bits to 8 bits. A *clip* is one sequence folder (one
intersection approach), frames in time-stamp order. Splits come from ``<root>/splits.json``
when present, else clips are split 70/10/20 by a hash of their id (stable across machines).

DTLD -> our states: red, yellow, green, off map to themselves; ``red_yellow`` maps to red in
the 4-state set (it still means stop; the 6-state set keeps it); ``unknown`` is an ignore
region in the 4-state set. Lights not facing the camera (``direction`` != front) and
reflections are ignore regions: their state cannot be seen. ``occluded`` sets visibility 0.5.
DTLD has no per-light distance (NaN: the distance breakdown is then empty).

Target policy (:class:`TargetPolicy`): a light is a ground-truth object when its visibility is
at least ``min_visibility`` (default 0.2: at least a fifth of the head is seen, so at least one
lamp position may be visible) and both box sides are at least ``min_box_px`` (default 2 px) and
its state is in the state set; every other light is an *ignore region*: detections on it are
neither true nor false positives. The state label is the true state, also when the lamp imaged
dark because of LED flicker (``flickered_dark``): recovering it is what the past frames are for.
A light whose ``state_seen`` is false (a head cut by the frame edge with the lamps that tell its
state outside the image, see :func:`tlsim.render.groundtruth.state_seen`) is an ignore region
whatever the policy, like DTLD's ``unknown``.

Coordinates are ``xyxy`` pixels with the origin at the top-left corner (``u`` right, ``v`` down).

The training dataset (augmentation, class balancing) is :mod:`tlsim.vitlr.dataset`.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import cv2
import numpy as np

from tlsim.errors import TlsimError
from tlsim.vitlr.config import STATE_SETS
from tlsim.vitlr.postprocess import Letterbox

SPLITS = ("train", "val", "test")
#: Per-light boolean flags read from the labels (``flicker`` is STLD's ``flickered_dark``).
FLAGS = ("occluded", "truncated", "blurred", "small", "flicker")


class DatasetError(TlsimError):
    """A dataset folder, split file or label file is missing or malformed."""


@dataclass(frozen=True)
class TargetPolicy:
    """Which labelled lights count as ground truth (the rest are ignore regions).

    Attributes:
        min_visibility: least visible fraction of the head (0..1).
        min_box_px: least box width and height [px, source frame].
    """

    min_visibility: float = 0.2
    min_box_px: float = 2.0


@dataclass
class FrameLabels:
    """The labels of one frame; arrays have one row per labelled light (K lights).

    Attributes:
        path: image file.
        boxes: (K, 4) float32 xyxy [px, source frame].
        state4: K state names in the 4-state set, or None (no 4-state label).
        state6: K state names in the 6-state set (lower case), or None.
        visibility: (K,) float32 visible fraction.
        distance_m: (K,) float32 distance from the camera [m] (NaN when unknown).
        flags: name -> (K,) bool, for every name in :data:`FLAGS`.
        arrows: K arrow labels ("none", "left", "right", "straight", ...).
        forced_ignore: (K,) bool, lights that are ignore regions whatever the policy
            (DTLD: back side, reflections).
    """

    path: Path
    boxes: np.ndarray
    state4: list
    state6: list
    visibility: np.ndarray
    distance_m: np.ndarray
    flags: dict
    arrows: list
    forced_ignore: np.ndarray

    def __len__(self) -> int:
        return int(self.boxes.shape[0])


@dataclass
class Clip:
    """One clip of consecutive frames.

    Attributes:
        clip_id: its id.
        width, height: source frame size [px].
        fps: frame rate [Hz].
        conditions: per-clip conditions (night, exposure_mode, glare, ...), as in labels.json.
        frames: the frames in time order.
        image_format: ``"rgb"`` (JPEG/PNG) or ``"dtld_raw"`` (12-bit Bayer TIFF).
        camera: the rig camera that took it (labels without the field: ``wide``).
    """

    clip_id: str
    width: int
    height: int
    fps: float
    conditions: dict
    frames: list
    image_format: str = "rgb"
    camera: str = "wide"


@dataclass
class Targets:
    """Ground truth of one frame after the policy, in some pixel frame.

    Attributes:
        boxes: (k, 4) float32 xyxy of the ground-truth lights.
        labels: (k,) int64 state index.
        ignore: (j, 4) float32 xyxy of the ignore regions.
        index: (k,) int64 row of each ground-truth light in the :class:`FrameLabels`.
        ignore_index: (j,) int64 row of each ignore region in the :class:`FrameLabels`.
    """

    boxes: np.ndarray
    labels: np.ndarray
    ignore: np.ndarray
    index: np.ndarray
    ignore_index: np.ndarray


def make_targets(frame: FrameLabels, policy: TargetPolicy, state_set: str) -> Targets:
    """Apply the policy to one frame's labels (source pixels)."""
    states = STATE_SETS[state_set]
    names = frame.state4 if state_set == "4" else frame.state6
    k = len(frame)
    lab = np.full(k, -1, dtype=np.int64)
    for i in range(k):
        name = names[i] if names is not None else None
        if name in states:
            lab[i] = states.index(name)
    w = frame.boxes[:, 2] - frame.boxes[:, 0] if k else np.zeros(0, np.float32)
    h = frame.boxes[:, 3] - frame.boxes[:, 1] if k else np.zeros(0, np.float32)
    good = (
        (lab >= 0)
        & (frame.visibility >= policy.min_visibility)
        & (w >= policy.min_box_px)
        & (h >= policy.min_box_px)
        & ~frame.forced_ignore
    )
    gi, ii = np.nonzero(good)[0], np.nonzero(~good)[0]
    return Targets(frame.boxes[gi].reshape(-1, 4), lab[gi], frame.boxes[ii].reshape(-1, 4), gi, ii)


# -- readers -------------------------------------------------------------------------------------


def _read_json(path: Path) -> object:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DatasetError(
            f"{path}: file not found", "check the --data folder and that the dataset was written"
        ) from None
    except json.JSONDecodeError as err:
        raise DatasetError(
            f"{path}: malformed JSON (line {err.lineno}: {err.msg})", "regenerate or fix that file"
        ) from None


def read_stld(root: str | os.PathLike, split: str) -> list[Clip]:
    """The clips of ``split`` (train, val or test) of an STLD dataset folder."""
    root = Path(root)
    if split not in SPLITS:
        raise DatasetError(f"split {split!r} is unknown", f"use one of {', '.join(SPLITS)}")
    if not root.is_dir():
        raise DatasetError(
            f"dataset folder {root} does not exist", "pass --data pointing at a dataset written by tlsim.render.dataset"
        )
    splits = _read_json(root / "splits.json")
    if not isinstance(splits, dict) or split not in splits:
        raise DatasetError(f"{root / 'splits.json'}: no '{split}' list", "regenerate the dataset")
    clips = []
    for clip_id in splits[split]:
        clips.append(read_stld_clip(root / "clips" / str(clip_id)))
    return clips


def read_stld_clip(folder: Path) -> Clip:
    path = folder / "labels.json"
    data = _read_json(path)
    try:
        width, height = int(data["width"]), int(data["height"])
        frames = []
        for fr in data["frames"]:
            lights = fr["lights"]
            k = len(lights)
            boxes = np.array([l["box"] for l in lights], dtype=np.float32).reshape(k, 4)
            flags = {
                name: np.array(
                    [bool(l.get("flickered_dark" if name == "flicker" else name, False)) for l in lights], dtype=bool
                )
                for name in FLAGS
            }
            frames.append(
                FrameLabels(
                    path=folder / fr["file"],
                    boxes=boxes,
                    state4=[str(l["state"]).lower() for l in lights],
                    state6=[str(l.get("state6", l["state"])).lower() for l in lights],
                    visibility=np.array([float(l.get("visibility", 1.0)) for l in lights], dtype=np.float32),
                    distance_m=np.array([float(l.get("distance_m", math.nan)) for l in lights], dtype=np.float32),
                    flags=flags,
                    arrows=[str(l.get("arrow", "none")) for l in lights],
                    forced_ignore=np.array([not bool(l.get("state_seen", True)) for l in lights], dtype=bool),
                )
            )
        return Clip(
            str(data.get("clip_id", folder.name)),
            width,
            height,
            float(data.get("fps", 15.0)),
            dict(data.get("conditions", {})),
            frames,
            camera=str(data.get("camera", "wide")),
        )
    except (KeyError, TypeError, ValueError) as err:
        raise DatasetError(
            f"{path}: malformed labels ({type(err).__name__}: {err})", "regenerate the clip with tlsim.render.dataset"
        ) from None


#: DTLD v2 state -> (4-state name or None, 6-state name).
_DTLD_STATES = {
    "red": ("red", "red"),
    "yellow": ("yellow", "yellow"),
    "red_yellow": ("red", "red_yellow"),
    "green": ("green", "green"),
    "off": ("off", "off"),
    "unknown": (None, "unknown"),
}
_DTLD_ARROWS = {"arrow_left": "left", "arrow_right": "right", "arrow_straight": "straight"}
DTLD_SIZE = (2048, 1024)  # (W, H) of DTLD's left camera images [px]
_DTLD_SMALL_PX = 10.0  # box width below which a DTLD light counts as "small" [px, source frame]


def _dtld_label_files(root: Path) -> list[Path]:
    if root.is_file():
        return [root]
    if not root.is_dir():
        raise DatasetError(
            f"DTLD path {root} does not exist", "pass --data pointing at the DTLD folder or a label .json"
        )
    files = sorted(p for p in root.rglob("*.json") if p.name != "splits.json")
    if not files:
        raise DatasetError(f"{root}: no DTLD label .json files found", "put DTLD_labels_v2.0/*.json under the folder")
    return files


def _dtld_image(path_str: str, root: Path) -> Path:
    p = Path(path_str)
    if p.is_file():
        return p
    base = root if root.is_dir() else root.parent
    parts = Path(path_str.replace("\\", "/")).parts
    return base.joinpath(*parts[-4:]) if len(parts) >= 4 else base / p.name


def _hash_split(clip_id: str) -> str:
    u = int(hashlib.sha1(clip_id.encode()).hexdigest()[:8], 16) / 0xFFFFFFFF
    return "train" if u < 0.7 else ("val" if u < 0.8 else "test")


def read_dtld(root: str | os.PathLike, split: str) -> list[Clip]:
    """The clips of ``split`` from DTLD v2 JSON label file(s) under ``root`` (see module doc)."""
    root = Path(root)
    if split not in SPLITS:
        raise DatasetError(f"split {split!r} is unknown", f"use one of {', '.join(SPLITS)}")
    sequences: dict[str, list[tuple[float, Path, list]]] = {}
    for file in _dtld_label_files(root):
        data = _read_json(file)
        try:
            images = data["images"]
            for img in images:
                path = _dtld_image(str(img["image_path"]), root)
                seq = "/".join(Path(str(img["image_path"]).replace("\\", "/")).parts[-4:-1])
                sequences.setdefault(seq, []).append((float(img.get("time_stamp", 0.0)), path, list(img["labels"])))
        except (KeyError, TypeError, ValueError) as err:
            raise DatasetError(
                f"{file}: not a DTLD v2 label file ({type(err).__name__}: {err})",
                "pass the v2.0 .json labels (the .yml v1 labels are not supported)",
            ) from None
    split_file = (root if root.is_dir() else root.parent) / "splits.json"
    chosen = None
    if split_file.is_file():
        splits = _read_json(split_file)
        chosen = set(map(str, splits.get(split, []))) if isinstance(splits, dict) else None
    clips = []
    for seq in sorted(sequences):
        in_split = seq in chosen if chosen is not None else _hash_split(seq) == split
        if not in_split:
            continue
        items = sorted(sequences[seq], key=lambda it: it[0])
        w, h = _image_size(items[0][1]) or DTLD_SIZE
        frames = [_dtld_frame(path, labels, seq, w, h) for _, path, labels in items]
        clips.append(Clip(seq, w, h, 15.0, {}, frames, image_format="dtld_raw"))
    return clips


def _image_size(path: Path) -> tuple[int, int] | None:
    """(W, H) of an image file, or None when it cannot be read (reported later, at load)."""
    if not path.is_file():
        return None
    img = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    return None if img is None else (int(img.shape[1]), int(img.shape[0]))


def _dtld_frame(path: Path, labels: list, seq: str, w: int, h: int) -> FrameLabels:
    k = len(labels)
    try:
        boxes = np.array(
            [[l["x"], l["y"], l["x"] + l["w"], l["y"] + l["h"]] for l in labels], dtype=np.float32
        ).reshape(k, 4)
        attrs = [dict(l.get("attributes", {})) for l in labels]
    except (KeyError, TypeError) as err:
        raise DatasetError(f"DTLD sequence {seq}: malformed label ({err})", "check the label file") from None
    state4, state6 = [], []
    for a in attrs:
        s4, s6 = _DTLD_STATES.get(str(a.get("state", "unknown")), (None, "unknown"))
        state4.append(s4)
        state6.append(s6)
    occluded = np.array([a.get("occlusion") == "occluded" for a in attrs], dtype=bool)
    truncated = (boxes[:, 0] <= 0) | (boxes[:, 1] <= 0) | (boxes[:, 2] >= w) | (boxes[:, 3] >= h)
    boxes[:, [0, 2]] = boxes[:, [0, 2]].clip(0, w)
    boxes[:, [1, 3]] = boxes[:, [1, 3]].clip(0, h)
    flags = {
        "occluded": occluded,
        "truncated": truncated,
        "blurred": np.zeros(k, bool),
        "small": (boxes[:, 2] - boxes[:, 0]) < _DTLD_SMALL_PX,
        "flicker": np.zeros(k, bool),
    }
    forced = np.array(
        [a.get("direction", "front") != "front" or a.get("reflection") == "reflected" for a in attrs], dtype=bool
    )
    return FrameLabels(
        path,
        boxes,
        state4,
        state6,
        np.where(occluded, 0.5, 1.0).astype(np.float32),
        np.full(k, math.nan, np.float32),
        flags,
        [_DTLD_ARROWS.get(str(a.get("pictogram")), "none") for a in attrs],
        forced.reshape(k),
    )


DataFormat = Literal["stld", "dtld"]


def read_clips(root: str | os.PathLike, split: str, data_format: str = "stld") -> list[Clip]:
    """The clips of one split, in either format."""
    if data_format == "stld":
        return read_stld(root, split)
    if data_format == "dtld":
        return read_dtld(root, split)
    raise DatasetError(f"data format {data_format!r} is unknown", "use --data-format stld or dtld")


def load_image(path: Path, image_format: str = "rgb") -> np.ndarray:
    """One frame as uint8 RGB (H, W, 3)."""
    if image_format == "dtld_raw" and path.suffix.lower() in (".tif", ".tiff"):
        raw = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        if raw is None:
            raise DatasetError(f"{path}: cannot read image", "check that the DTLD images are unpacked there")
        if raw.ndim == 2:
            bgr = cv2.cvtColor(raw, cv2.COLOR_BAYER_GB2BGR)
            bgr = np.right_shift(bgr, 4).astype(np.uint8) if bgr.dtype == np.uint16 else bgr
        else:
            bgr = raw if raw.dtype == np.uint8 else np.right_shift(raw, 4).astype(np.uint8)
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise DatasetError(f"{path}: cannot read image", "check that the dataset was written completely")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def load_frame(clip: Clip, k: int, letterbox: Letterbox) -> np.ndarray:
    """Frame k of ``clip`` as uint8 RGB in the network input size (letterboxed)."""
    path = clip.frames[k].path
    img = load_image(path, clip.image_format)
    if img.shape[:2] != (clip.height, clip.width):
        raise DatasetError(
            f"{path}: image is {img.shape[1]}x{img.shape[0]}, its labels say {clip.width}x{clip.height}",
            "regenerate the clip or fix width/height in its labels",
        )
    return letterbox.apply(img)


def frame_window(t: int, n: int, stride: int = 1) -> list[int]:
    """Frame indices read for the current frame t, oldest first: ``t - (n - 1) stride .. t``.

    Before the clip's start the first frame is repeated, as a runtime does at start-up.
    """
    return [max(0, t - (n - 1 - k) * stride) for k in range(n)]
