"""Pre- and post-processing shared by every ViTLR backend (torch, ONNX and RKNN).

numpy and OpenCV only, no torch, so a runtime that holds just an ONNX/RKNN file can use it.

Pre-processing
--------------
A source frame ``(src_h, src_w, 3)`` uint8 RGB is *letterboxed* into the network input
``(in_h, in_w)``: scaled by ``min(in_w / src_w, in_h / src_h)`` and padded at the right and
bottom with zeros, so source pixel ``(u, v)`` lands on input pixel ``(u * scale, v * scale)``.
For the renderer's 640 x 384 frames and the default 640 x 384 input this is the identity. The
network input is float32 ``(3, in_h, in_w)`` RGB in [0, 1] (an RKNN config uses mean 0, std 255).

Post-processing
---------------
The head gives per query a box ``(cx, cy, w, h)`` normalised to the input size and ``l + 1``
logits, the last being "no object". A query becomes one detection: its state is the argmax of
the ``l`` state logits and its score is the sigmoid of that logit (the no-object logit is only
trained against, it does not enter the score). One-to-one matching in training makes NMS
unnecessary in principle; in practice the nano model leaves a few duplicates on large, near
lights, so :func:`decode` can drop a detection that overlaps a higher-scored one of the same
state (``nms_iou``, per model: ``VitlrConfig.nms_iou``; 0 = off). Boxes are returned as
``xyxy`` in *source* pixels, clipped to the source image.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class Letterbox:
    """How a source frame maps into the network input: ``input = source * scale``.

    Attributes:
        scale: input pixels per source pixel.
        src_w, src_h: source frame size [px].
        in_w, in_h: network input size [px].
    """

    scale: float
    src_w: int
    src_h: int
    in_w: int
    in_h: int

    @classmethod
    def fit(cls, src_w: int, src_h: int, in_w: int, in_h: int) -> "Letterbox":
        """The largest scale that fits the whole source frame into the input."""
        return cls(min(in_w / src_w, in_h / src_h), int(src_w), int(src_h), int(in_w), int(in_h))

    @property
    def identity(self) -> bool:
        return self.scale == 1.0 and self.src_w == self.in_w and self.src_h == self.in_h

    def apply(self, image: np.ndarray) -> np.ndarray:
        """(src_h, src_w, C) -> (in_h, in_w, C), same dtype; content top-left, zero padding."""
        if self.identity:
            return image
        w = min(self.in_w, round(self.src_w * self.scale))
        h = min(self.in_h, round(self.src_h * self.scale))
        interp = cv2.INTER_AREA if self.scale < 1 else cv2.INTER_LINEAR
        resized = cv2.resize(image, (w, h), interpolation=interp)
        out = np.zeros((self.in_h, self.in_w) + image.shape[2:], dtype=image.dtype)
        out[:h, :w] = resized
        return out

    def boxes_to_input(self, boxes: np.ndarray) -> np.ndarray:
        """(K, 4) xyxy source px -> input px."""
        return np.asarray(boxes, dtype=np.float32) * np.float32(self.scale)

    def boxes_to_source(self, boxes: np.ndarray) -> np.ndarray:
        """(K, 4) xyxy input px -> source px, clipped to the source frame."""
        out = np.asarray(boxes, dtype=np.float32) / np.float32(self.scale)
        out[:, [0, 2]] = out[:, [0, 2]].clip(0, self.src_w)
        out[:, [1, 3]] = out[:, [1, 3]].clip(0, self.src_h)
        return out


def to_input(frames: np.ndarray) -> np.ndarray:
    """uint8 RGB frames (..., H, W, 3) -> float32 (..., 3, H, W) in [0, 1]."""
    x = np.asarray(frames, dtype=np.float32) * np.float32(1.0 / 255.0)
    return np.moveaxis(x, -1, -3).copy()


@dataclass(frozen=True)
class Detections:
    """Detections of one frame.

    Attributes:
        boxes: (D, 4) float32 xyxy [px] (source frame unless a name says otherwise).
        states: (D,) int64 state index (see ``VitlrConfig.states``).
        scores: (D,) float32 in [0, 1], sorted descending.
        queries: (D,) int64 index of the query each came from.
    """

    boxes: np.ndarray
    states: np.ndarray
    scores: np.ndarray
    queries: np.ndarray

    def __len__(self) -> int:
        return int(self.scores.shape[0])


def maps_to_queries(box_map: np.ndarray, logit_map: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Head maps (B, 4, qh, qw), (B, l + 1, qh, qw) -> (B, m, 4), (B, m, l + 1), row-major."""
    b, c, qh, qw = box_map.shape
    boxes = box_map.reshape(b, c, qh * qw).transpose(0, 2, 1)
    logits = logit_map.reshape(b, logit_map.shape[1], qh * qw).transpose(0, 2, 1)
    return boxes, logits


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


def nms(xyxy: np.ndarray, labels: np.ndarray, iou: float) -> np.ndarray:
    """Greedy per-label non-maximum suppression of boxes already in descending score order.

    Returns the indices kept (ascending, so still in score order): a box is dropped when its IoU
    with a kept, earlier box of the same label exceeds ``iou``.
    """
    xyxy = np.asarray(xyxy, dtype=np.float64).reshape(-1, 4)
    area = np.clip(xyxy[:, 2] - xyxy[:, 0], 0, None) * np.clip(xyxy[:, 3] - xyxy[:, 1], 0, None)
    dropped = np.zeros(len(xyxy), dtype=bool)
    for i in range(len(xyxy)):
        if dropped[i]:
            continue
        rest = np.arange(i + 1, len(xyxy))
        rest = rest[~dropped[rest] & (labels[rest] == labels[i])]
        if not len(rest):
            continue
        lt = np.maximum(xyxy[rest, :2], xyxy[i, :2])
        rb = np.minimum(xyxy[rest, 2:], xyxy[i, 2:])
        inter = np.clip(rb - lt, 0, None).prod(axis=1)
        union = area[rest] + area[i] - inter
        dropped[rest[inter > iou * np.maximum(union, 1e-12)]] = True
    return np.nonzero(~dropped)[0]


def decode(
    boxes: np.ndarray,
    logits: np.ndarray,
    letterbox: Letterbox,
    score_threshold: float = 0.01,
    max_detections: int = 100,
    nms_iou: float = 0.0,
) -> Detections:
    """One frame's query outputs -> :class:`Detections` in source pixels.

    Args:
        boxes: (m, 4) normalised cxcywh of the network input.
        logits: (m, l + 1); the last column is no-object.
        letterbox: the input <-> source mapping.
        score_threshold: detections scoring below it are dropped.
        max_detections: at most this many, highest scores first.
        nms_iou: drop a detection whose IoU with a higher-scored one of the same state exceeds
            this (0 = off).
    """
    boxes = np.asarray(boxes, dtype=np.float32)
    logits = np.asarray(logits, dtype=np.float32)
    state_logits = logits[:, :-1]
    states = state_logits.argmax(axis=1)
    scores = _sigmoid(state_logits[np.arange(len(states)), states]).astype(np.float32)
    keep = np.nonzero(scores >= score_threshold)[0]
    keep = keep[np.argsort(-scores[keep], kind="stable")]
    b = boxes[keep]
    sx, sy = np.float32(letterbox.in_w), np.float32(letterbox.in_h)
    xyxy = np.stack(
        [
            (b[:, 0] - b[:, 2] / 2) * sx,
            (b[:, 1] - b[:, 3] / 2) * sy,
            (b[:, 0] + b[:, 2] / 2) * sx,
            (b[:, 1] + b[:, 3] / 2) * sy,
        ],
        axis=1,
    ).reshape(-1, 4)
    if nms_iou > 0:
        kept = nms(xyxy, states[keep], nms_iou)
        keep, xyxy = keep[kept], xyxy[kept]
    keep, xyxy = keep[:max_detections], xyxy[:max_detections]
    return Detections(
        letterbox.boxes_to_source(xyxy), states[keep].astype(np.int64), scores[keep], keep.astype(np.int64)
    )
