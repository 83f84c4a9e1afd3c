"""The ViTLR training set: samples of n frames with their targets, augmentation and class balancing.

Frames and labels come from the readers of :mod:`tlsim.vitlr.data`. One augmentation draw is
applied alike to the n frames of a sample (a consistent camera); the draw depends only on
``(seed, epoch, index)``, so a resumed run sees the same data.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import cv2
import numpy as np

from tlsim.vitlr.config import STATE_SETS
from tlsim.vitlr.data import Clip, DatasetError, FrameLabels, TargetPolicy, frame_window, load_frame, make_targets
from tlsim.vitlr.postprocess import Letterbox

_ARROW_FLIP = {"left": "right", "right": "left"}
#: The default target policy (frozen, so one shared instance is safe).
_DEFAULT_POLICY = TargetPolicy()


@dataclass(frozen=True)
class AugmentConfig:
    """Training augmentation; one draw is applied alike to all n frames of a sample.

    Attributes:
        enabled: off for validation and evaluation.
        brightness_ev: exposure jitter, gain ``2 ** U(-b, b)`` [EV].
        contrast: contrast jitter ``1 + U(-c, c)`` around the frame mean.
        saturation: saturation jitter ``1 + U(-s, s)``.
        noise_std_dn: per-frame Gaussian noise std [DN of 255], drawn ``U(0, std)``.
        scale_min, scale_max: scale jitter (log-uniform).
        flip_prob: horizontal flip probability (arrow labels are swapped left <-> right).
        crop_w, crop_h: training crop size [px]; 0 means the full network input. The network is
            translation-equivariant, so crop-trained weights run on full frames.
        crop_on_light_prob: probability that the crop is placed to contain a random light.
        min_kept_fraction: a light cut by the crop stays a target when at least this fraction
            of its box is inside; otherwise it becomes an ignore region.

    No hue jitter: hue is what tells red from yellow from green.
    """

    enabled: bool = True
    brightness_ev: float = 0.6
    contrast: float = 0.25
    saturation: float = 0.3
    noise_std_dn: float = 4.0
    scale_min: float = 0.8
    scale_max: float = 1.25
    flip_prob: float = 0.5
    crop_w: int = 320
    crop_h: int = 192
    crop_on_light_prob: float = 0.8
    min_kept_fraction: float = 0.6


@dataclass
class Sample:
    """What :class:`VitlrDataset` returns.

    Attributes:
        frames: float32 (n, 3, H, W) RGB in [0, 1], oldest first, the last is frame t.
        boxes: float32 (k, 4) xyxy [px, network input / crop] of the ground truth of frame t.
        labels: int64 (k,) state index.
        ignore: float32 (j, 4) xyxy [px] ignore regions.
        arrows: k arrow labels (after a flip).
        key: (clip index, frame index).
    """

    frames: np.ndarray
    boxes: np.ndarray
    labels: np.ndarray
    ignore: np.ndarray
    arrows: list
    key: tuple


class VitlrDataset:
    """All frames of some clips as training/validation samples (a torch-style map dataset).

    ``ds[i]`` is the :class:`Sample` for frame t of a clip with its n - 1 predecessors, in the
    network input size (letterboxed), augmented when ``augment.enabled``. The draw depends only on
    ``(seed, epoch, i)``: call :meth:`set_epoch` each epoch; the same seed gives the same data.
    """

    def __init__(
        self,
        clips: Sequence[Clip],
        frames: int,
        input_size: tuple[int, int],
        state_set: str = "4",
        policy: TargetPolicy = _DEFAULT_POLICY,
        augment: AugmentConfig = AugmentConfig(enabled=False),
        seed: int = 0,
        frame_stride: int = 1,
        balance: float = 0.0,
        near_weight: float = 1.0,
        near_m: float = 20.0,
        flicker_weight: float = 1.0,
    ) -> None:
        self.clips = list(clips)
        self.n = int(frames)
        self.input_size = (int(input_size[0]), int(input_size[1]))
        self.state_set = state_set
        self.policy = policy
        self.augment = augment
        self.seed = int(seed)
        self.stride = int(frame_stride)
        self.epoch = 0
        self.index = [(ci, t) for ci, c in enumerate(self.clips) for t in range(len(c.frames))]
        self.balance = float(balance)
        if self.balance < 0:
            raise DatasetError(f"balance {balance} is negative", "pass 0 (uniform) or a positive power such as 0.5")
        if not (near_weight >= 1.0 and near_m > 0):  # also rejects NaN
            raise DatasetError(
                f"near weight {near_weight} / near distance {near_m} m out of range",
                "pass a near weight >= 1 (1 = off) and a distance > 0 m",
            )
        #: Lights nearer than ``near_m`` [m] weigh ``near_weight`` times more when drawing frames
        #: and crop centres (they are a few % of the lights but govern the stop).
        self.near_weight, self.near_m = float(near_weight), float(near_m)
        if not flicker_weight >= 1.0:  # also rejects NaN
            raise DatasetError(f"flicker weight {flicker_weight} out of range", "pass a flicker weight >= 1 (1 = off)")
        #: Lights that LED flicker leaves dark in frame t (``flicker`` flag) weigh ``flicker_weight``
        #: times more: they look off but are lit, and extra dark-head data pushes them towards off.
        self.flicker_weight = float(flicker_weight)
        self._frame_targets: list | None = None
        #: Per-state weight (n_max / n_state) ** balance: all ones when balance is 0.
        self.state_weights = np.ones(len(STATE_SETS[state_set]))
        if self.balance > 0:
            counts = self.state_counts().astype(np.float64)
            self.state_weights = np.where(counts > 0, (counts.max() / np.maximum(counts, 1.0)) ** self.balance, 0.0)
        if augment.enabled and augment.crop_w and augment.crop_h:
            if augment.crop_w > self.input_size[0] or augment.crop_h > self.input_size[1]:
                raise DatasetError(
                    f"crop {augment.crop_w}x{augment.crop_h} is larger than the input "
                    f"{self.input_size[0]}x{self.input_size[1]}",
                    "use a smaller --crop or 0 (full frame)",
                )

    def __len__(self) -> int:
        return len(self.index)

    def light_boost(self, frame: FrameLabels, index: np.ndarray) -> np.ndarray:
        """State-free weight of ``frame``'s lights ``index``: :attr:`near_weight` when nearer than
        :attr:`near_m` (unknown distance: not near), times :attr:`flicker_weight` when LED flicker
        leaves the light dark in this frame."""
        near = np.nan_to_num(frame.distance_m[index], nan=np.inf) < self.near_m
        flickered = np.asarray(frame.flags["flicker"], bool)[index]
        return np.where(near, self.near_weight, 1.0) * np.where(flickered, self.flicker_weight, 1.0)

    def _targets_per_frame(self) -> list:
        """``(labels, boost)`` of every index's target lights (:meth:`light_boost`), computed once."""
        if self._frame_targets is None:
            self._frame_targets = []
            for ci, t in self.index:
                frame = self.clips[ci].frames[t]
                tg = make_targets(frame, self.policy, self.state_set)
                self._frame_targets.append((tg.labels, self.light_boost(frame, tg.index)))
        return self._frame_targets

    def state_counts(self) -> np.ndarray:
        """Target lights per state index over every sample's frame t (the policy applied)."""
        counts = np.zeros(len(STATE_SETS[self.state_set]), np.int64)
        for labels, _ in self._targets_per_frame():
            np.add.at(counts, labels, 1)
        return counts

    def light_weights(self, labels: np.ndarray, boost: np.ndarray) -> np.ndarray:
        """Weight of each target light: its state weight times its :meth:`light_boost`."""
        return self.state_weights[labels] * boost

    def sample_weights(self) -> np.ndarray:
        """Sampling weight per index: the largest :meth:`light_weights` among its target lights
        (1 for a frame without any), so frames showing a rare state, a near light or a
        flicker-dark one are drawn more often."""
        return np.array(
            [
                max(1.0, float(self.light_weights(lab, boost).max())) if len(lab) else 1.0
                for lab, boost in self._targets_per_frame()
            ]
        )

    @property
    def weighted(self) -> bool:
        """Whether frames are drawn by :meth:`sample_weights` rather than uniformly."""
        return self.balance > 0 or self.near_weight > 1.0 or self.flicker_weight > 1.0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def output_size(self) -> tuple[int, int]:
        """(W, H) of the returned frames."""
        a = self.augment
        if a.enabled and a.crop_w and a.crop_h:
            return a.crop_w, a.crop_h
        return self.input_size

    def __getitem__(self, i: int) -> Sample:
        ci, t = self.index[i]
        clip = self.clips[ci]
        lb = Letterbox.fit(clip.width, clip.height, *self.input_size)
        imgs = [load_frame(clip, k, lb) for k in frame_window(t, self.n, self.stride)]
        tg = make_targets(clip.frames[t], self.policy, self.state_set)
        boxes, ignore = lb.boxes_to_input(tg.boxes), lb.boxes_to_input(tg.ignore)
        arrows = [clip.frames[t].arrows[j] for j in tg.index]
        labels = tg.labels
        if self.augment.enabled:
            rng = np.random.default_rng([self.seed, self.epoch, i])
            boost = self.light_boost(clip.frames[t], tg.index)
            imgs, boxes, labels, ignore, arrows = self._augment(rng, imgs, boxes, labels, ignore, arrows, boost)
            frames = np.stack(imgs).transpose(0, 3, 1, 2)
        else:
            frames = np.stack(imgs).astype(np.float32).transpose(0, 3, 1, 2) * np.float32(1 / 255)
        return Sample(
            np.ascontiguousarray(frames, dtype=np.float32),
            boxes.astype(np.float32).reshape(-1, 4),
            labels.astype(np.int64),
            ignore.astype(np.float32).reshape(-1, 4),
            arrows,
            (ci, t),
        )

    def _augment(self, rng: np.random.Generator, imgs, boxes, labels, ignore, arrows, boost):
        a = self.augment
        in_w, in_h = self.input_size
        out_w, out_h = self.output_size()
        # Geometry: scale, then an (out_w, out_h) window, the same for every frame.
        s = float(np.exp(rng.uniform(np.log(a.scale_min), np.log(a.scale_max))))
        sw, sh = max(1, round(in_w * s)), max(1, round(in_h * s))
        s_x, s_y = sw / in_w, sh / in_h
        sc = np.array([s_x, s_y, s_x, s_y], np.float32)
        boxes, ignore = boxes * sc, ignore * sc
        lo_x, hi_x = min(0, sw - out_w), max(0, sw - out_w)
        lo_y, hi_y = min(0, sh - out_h), max(0, sh - out_h)
        if len(boxes) and rng.random() < a.crop_on_light_prob:
            if self.weighted:  # centre the crop on rare states, near and flicker-dark lights more often too
                w = self.light_weights(labels, boost) + 1e-9
                b = boxes[rng.choice(len(boxes), p=w / w.sum())]
            else:
                b = boxes[rng.integers(len(boxes))]
            lo_x, hi_x = _clamp_range(b[2] - out_w, b[0], lo_x, hi_x)
            lo_y, hi_y = _clamp_range(b[3] - out_h, b[1], lo_y, hi_y)
        ox = int(np.floor(rng.uniform(lo_x, hi_x + 1e-6)))
        oy = int(np.floor(rng.uniform(lo_y, hi_y + 1e-6)))
        flip = rng.random() < a.flip_prob
        # Photometric draw, shared by the frames (a consistent camera); noise is per frame.
        gain = float(2.0 ** rng.uniform(-a.brightness_ev, a.brightness_ev))
        contrast = 1.0 + float(rng.uniform(-a.contrast, a.contrast))
        sat = 1.0 + float(rng.uniform(-a.saturation, a.saturation))
        noise = float(rng.uniform(0, a.noise_std_dn)) / 255.0
        out = []
        for img in imgs:
            if (sw, sh) != (in_w, in_h):
                img = cv2.resize(img, (sw, sh), interpolation=cv2.INTER_LINEAR)
            canvas = np.zeros((out_h, out_w, 3), np.uint8)
            x0, y0 = max(0, ox), max(0, oy)
            x1, y1 = min(sw, ox + out_w), min(sh, oy + out_h)
            canvas[y0 - oy : y1 - oy, x0 - ox : x1 - ox] = img[y0:y1, x0:x1]
            if flip:
                canvas = canvas[:, ::-1]
            f = canvas.astype(np.float32) * np.float32(gain / 255.0)
            mean = f.mean()
            f = (f - mean) * np.float32(contrast) + mean
            grey = f.mean(axis=2, keepdims=True)
            f = (f - grey) * np.float32(sat) + grey
            if noise > 0:
                f = f + rng.normal(0.0, noise, f.shape).astype(np.float32)
            out.append(np.clip(f, 0.0, 1.0))
        shift = np.array([ox, oy, ox, oy], np.float32)
        boxes, ignore = boxes - shift, ignore - shift
        keep, clipped = _clip_boxes(boxes, out_w, out_h, a.min_kept_fraction, self.policy.min_box_px)
        _, ign_clipped = _clip_boxes(ignore, out_w, out_h, 0.0, 0.0)
        ign_vis = _visible(ignore, out_w, out_h)
        ignore = np.concatenate([ign_clipped[ign_vis], clipped[~keep & _visible(boxes, out_w, out_h)]])
        boxes, labels = clipped[keep], labels[keep]
        arrows = [arrows[j] for j in np.nonzero(keep)[0]]
        if flip:
            boxes = _flip(boxes, out_w)
            ignore = _flip(ignore, out_w)
            arrows = [_ARROW_FLIP.get(x, x) for x in arrows]
        return out, boxes, labels, ignore, arrows


def _clamp_range(lo: float, hi: float, lo_all: int, hi_all: int) -> tuple[int, int]:
    lo2, hi2 = max(lo_all, int(np.ceil(lo))), min(hi_all, int(np.floor(hi)))
    return (lo2, hi2) if lo2 <= hi2 else (lo_all, hi_all)


def _visible(boxes: np.ndarray, w: int, h: int) -> np.ndarray:
    return (boxes[:, 2] > 0) & (boxes[:, 0] < w) & (boxes[:, 3] > 0) & (boxes[:, 1] < h)


def _clip_boxes(boxes: np.ndarray, w: int, h: int, min_frac: float, min_px: float):
    """Clip (k, 4) boxes to the window; keep = enough of the box inside and big enough."""
    c = boxes.copy()
    c[:, [0, 2]] = c[:, [0, 2]].clip(0, w)
    c[:, [1, 3]] = c[:, [1, 3]].clip(0, h)
    area = (boxes[:, 2] - boxes[:, 0]) * (boxes[:, 3] - boxes[:, 1])
    cw, ch = c[:, 2] - c[:, 0], c[:, 3] - c[:, 1]
    frac = np.where(area > 0, cw * ch / np.maximum(area, 1e-6), 0.0)
    keep = (frac >= min_frac) & (cw >= min_px) & (ch >= min_px) & (cw > 0) & (ch > 0)
    return keep, c


def _flip(boxes: np.ndarray, w: int) -> np.ndarray:
    out = boxes.copy()
    out[:, 0], out[:, 2] = w - boxes[:, 2], w - boxes[:, 0]
    return out


def collate(samples: Sequence[Sample]):
    """Batch samples: (frames (B, n, 3, H, W) tensor, list of B target dicts of tensors)."""
    import torch  # lazy: the samples are numpy, torch is needed only to batch them (keeps the module light)

    frames = torch.from_numpy(np.stack([s.frames for s in samples]))
    targets = [
        {"boxes": torch.from_numpy(s.boxes), "labels": torch.from_numpy(s.labels), "ignore": torch.from_numpy(s.ignore)}
        for s in samples
    ]
    return frames, targets
