"""Detection metrics of the paper: mAP@0.5, precision/recall/F1 with the state required to match.

Matching follows the COCO evaluation (pycocotools ``COCOeval``, bbox, IoU threshold 0.5, area
"all") exactly, so our mAP equals pycocotools' on the same predictions (a test checks it):

* per image and per state, detections in descending score order (at most ``max_dets``) take the
  unmatched ground-truth box of that state with the highest IoU >= 0.5;
* *ignore regions* are COCO "crowd" boxes of every state: their overlap is intersection over the
  detection's area, they can absorb any number of detections, and a detection that lands on one
  (and on no real box) is neither a true nor a false positive;
* AP per state is COCO's 101-point interpolated average precision; **mAP@0.5** is the mean over
  the states that have ground truth in the evaluated set.

**Precision, recall and F1** pool the detections of all states (a detection of the wrong state is
a false positive, and the light it sits on a miss) and are reported at the score threshold that
maximises F1 over the evaluated set.

Breakdowns (:func:`restrict_gt`): for a subset of lights (a distance bin, or a flag such as
occluded), the other lights become ignore regions and only images holding at least one light of
the subset are kept; false positives are then counted on those images. Condition breakdowns
(night, exposure, glare) keep whole images (:func:`restrict_images`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np

#: COCO's recall thresholds.
REC_THRS = np.linspace(0.0, 1.0, 101)


@dataclass
class ImageRecord:
    """Ground truth and detections of one image (one current frame).

    Attributes:
        image_id: a unique int.
        gt_boxes: (k, 4) float xyxy [px]; gt_labels: (k,) int state index.
        ignore_boxes: (j, 4) float xyxy [px] regions that are neither TP nor FP.
        det_boxes: (d, 4) float xyxy [px]; det_labels: (d,) int; det_scores: (d,) float.
        gt_attrs: per-light attributes of the ground truth, name -> (k,) array
            (``distance_m`` and the flags of :data:`tlsim.vitlr.data.FLAGS`).
        conditions: per-image conditions (``night``, ``exposure_mode``, ``glare``, ...).
    """

    image_id: int
    gt_boxes: np.ndarray
    gt_labels: np.ndarray
    ignore_boxes: np.ndarray
    det_boxes: np.ndarray
    det_labels: np.ndarray
    det_scores: np.ndarray
    gt_attrs: dict = field(default_factory=dict)
    conditions: dict = field(default_factory=dict)


def _iou(d: np.ndarray, g: np.ndarray, crowd: np.ndarray) -> np.ndarray:
    """COCO IoU (D, G): intersection over union, or over the detection's area for crowd boxes."""
    if len(d) == 0 or len(g) == 0:
        return np.zeros((len(d), len(g)))
    lt = np.maximum(d[:, None, :2], g[None, :, :2])
    rb = np.minimum(d[:, None, 2:], g[None, :, 2:])
    inter = np.clip(rb - lt, 0, None).prod(-1)
    ad = ((d[:, 2] - d[:, 0]) * (d[:, 3] - d[:, 1]))[:, None]
    ag = ((g[:, 2] - g[:, 0]) * (g[:, 3] - g[:, 1]))[None, :]
    union = np.where(crowd[None, :], ad, ad + ag - inter)
    return np.where(union > 0, inter / np.where(union > 0, union, 1.0), 0.0)


def match_image(rec: ImageRecord, label: int, iou_thr: float = 0.5, max_dets: int = 100):
    """COCO greedy matching of one image for one state.

    Returns:
        (scores (d,), tp (d,) bool, ignored (d,) bool, n_gt): the detections of ``label`` kept
        (score order), whether each matched a real box, whether it matched an ignore region,
        and the number of real boxes of ``label``.
    """
    m = match_assignment(rec, label, iou_thr, max_dets)
    return rec.det_scores[m.order], m.gt_index >= 0, m.ignored, m.n_gt


@dataclass(frozen=True)
class Assignment:
    """The greedy matching of one image and state (:func:`match_assignment`).

    Attributes:
        order: (d,) indices into the image's detections of ``label``, in score order (at most
            ``max_dets``).
        gt_index: (d,) index into ``rec.gt_boxes`` of the light each took, or -1.
        ignored: (d,) bool, matched an ignore region (and no light).
        n_gt: lights of the state.
    """

    order: np.ndarray
    gt_index: np.ndarray
    ignored: np.ndarray
    n_gt: int


def match_assignment(rec: ImageRecord, label: int, iou_thr: float = 0.5, max_dets: int = 100) -> Assignment:
    """:func:`match_image` with the light each detection took (for error analysis)."""
    gsel = np.nonzero(rec.gt_labels == label)[0]
    g_real = rec.gt_boxes[gsel].reshape(-1, 4)
    g = np.concatenate([g_real, rec.ignore_boxes.reshape(-1, 4)]).astype(np.float64)
    crowd = np.zeros(len(g), dtype=bool)
    crowd[len(g_real) :] = True
    dsel = np.nonzero(rec.det_labels == label)[0]
    order = dsel[np.argsort(-rec.det_scores[dsel], kind="mergesort")][:max_dets]
    d = rec.det_boxes[order].reshape(-1, 4).astype(np.float64)
    ious = _iou(d, g, crowd)
    gt_index = np.full(len(d), -1, dtype=np.int64)
    ign = np.zeros(len(d), dtype=bool)
    gt_taken = np.zeros(len(g), dtype=bool)
    thr = min(iou_thr, 1 - 1e-10)
    for di in range(len(d)):
        best, m = thr, -1
        for gi in range(len(g)):
            if gt_taken[gi] and not crowd[gi]:
                continue
            if m > -1 and not crowd[m] and crowd[gi]:
                break  # real boxes come first; a real match beats any crowd region
            if ious[di, gi] < best:
                continue
            best, m = ious[di, gi], gi
        if m == -1:
            continue
        if crowd[m]:
            ign[di] = True
        else:
            gt_index[di] = gsel[m]
            gt_taken[m] = True
    return Assignment(order, gt_index, ign, int(len(g_real)))


def average_precision(scores: np.ndarray, tp: np.ndarray, n_gt: int) -> float:
    """COCO 101-point interpolated AP of scored detections (ignored ones already removed)."""
    if n_gt == 0:
        return float("nan")
    order = np.argsort(-scores, kind="mergesort")
    tps = tp[order].astype(np.float64)
    tp_sum = np.cumsum(tps)
    fp_sum = np.cumsum(1.0 - tps)
    rc = tp_sum / n_gt
    pr = tp_sum / (fp_sum + tp_sum + np.spacing(1))
    for i in range(len(pr) - 1, 0, -1):  # precision envelope
        if pr[i] > pr[i - 1]:
            pr[i - 1] = pr[i]
    inds = np.searchsorted(rc, REC_THRS, side="left")
    q = np.zeros(len(REC_THRS))
    valid = inds < len(pr)
    q[valid] = pr[inds[valid]]
    return float(q.mean())


def evaluate(
    records: Sequence[ImageRecord],
    num_states: int,
    iou_thr: float = 0.5,
    max_dets: int = 100,
    state_names: Sequence[str] | None = None,
) -> dict:
    """mAP@0.5, per-state AP and best-F1 precision/recall/F1 over ``records``.

    Returns a dict: ``map50``, ``ap`` (state name -> AP or None), ``precision``, ``recall``,
    ``f1``, ``score_threshold``, ``n_gt``, ``n_dets``, ``n_images``. Values are fractions in
    [0, 1]; ``map50`` etc. are None when the set holds no ground truth.
    """
    names = list(state_names) if state_names is not None else [str(i) for i in range(num_states)]
    ap = {}
    pooled_s, pooled_tp = [], []
    n_gt_total = 0
    for c in range(num_states):
        s_all, tp_all, n_gt = [], [], 0
        for rec in records:
            s, tp, ign, n = match_image(rec, c, iou_thr, max_dets)
            keep = ~ign
            s_all.append(s[keep])
            tp_all.append(tp[keep])
            n_gt += n
        s_c = np.concatenate(s_all) if s_all else np.zeros(0)
        tp_c = np.concatenate(tp_all) if tp_all else np.zeros(0, dtype=bool)
        ap[names[c]] = None if n_gt == 0 else average_precision(s_c, tp_c, n_gt)
        pooled_s.append(s_c)
        pooled_tp.append(tp_c)
        n_gt_total += n_gt
    valid = [v for v in ap.values() if v is not None]
    s = np.concatenate(pooled_s) if pooled_s else np.zeros(0)
    tp = np.concatenate(pooled_tp) if pooled_tp else np.zeros(0, dtype=bool)
    p, r, f1, thr = best_f1(s, tp, n_gt_total)
    return {
        "map50": float(np.mean(valid)) if valid else None,
        "ap": ap,
        "precision": p,
        "recall": r,
        "f1": f1,
        "score_threshold": thr,
        "n_gt": int(n_gt_total),
        "n_dets": int(len(s)),
        "n_images": len(records),
    }


def best_f1(scores: np.ndarray, tp: np.ndarray, n_gt: int):
    """(precision, recall, f1, threshold) at the score threshold with the highest F1."""
    if n_gt == 0:
        return None, None, None, None
    if len(scores) == 0:
        return 0.0, 0.0, 0.0, 1.0
    order = np.argsort(-scores, kind="mergesort")
    s, t = scores[order], tp[order].astype(np.float64)
    tps = np.cumsum(t)
    fps = np.cumsum(1 - t)
    # only cut between distinct scores: a threshold keeps all detections scoring >= it
    last = np.r_[s[1:] != s[:-1], True]
    prec = tps / (tps + fps)
    rec = tps / n_gt
    f1 = np.where(prec + rec > 0, 2 * prec * rec / np.maximum(prec + rec, 1e-12), 0.0)
    f1 = np.where(last, f1, -1.0)
    i = int(np.argmax(f1))
    return float(prec[i]), float(rec[i]), float(max(f1[i], 0.0)), float(s[i])


# -- breakdowns ----------------------------------------------------------------------------------


def restrict_gt(records: Sequence[ImageRecord], select: Callable[[ImageRecord], np.ndarray]) -> list[ImageRecord]:
    """Keep the lights ``select(rec)`` (a (k,) bool mask) as ground truth; the others become
    ignore regions; drop images with no selected light."""
    out = []
    for rec in records:
        mask = np.asarray(select(rec), dtype=bool).reshape(-1)
        if not mask.any():
            continue
        out.append(
            replace(
                rec,
                gt_boxes=rec.gt_boxes[mask],
                gt_labels=rec.gt_labels[mask],
                ignore_boxes=np.concatenate([rec.ignore_boxes.reshape(-1, 4), rec.gt_boxes[~mask].reshape(-1, 4)]),
                gt_attrs={k: np.asarray(v)[mask] for k, v in rec.gt_attrs.items()},
            )
        )
    return out


def restrict_images(records: Sequence[ImageRecord], select: Callable[[ImageRecord], bool]) -> list[ImageRecord]:
    """Keep whole images for which ``select(rec)`` is true."""
    return [rec for rec in records if select(rec)]


DISTANCE_BINS = {"0-20": (0.0, 20.0), "20-50": (20.0, 50.0), "50-100": (50.0, 100.0)}
# The paper analyses lights up to 100 m; the overall figure also holds the farther ones (at
# 640 px wide a head past 100 m is 1-3 px across), so the report splits the two ranges too.
RANGE_BINS = {"0-100": (0.0, 100.0), "100-inf": (100.0, float("inf"))}
# The far-light bins of the camera rig (a telephoto resolves heads out to 200 m and beyond).
REACH_BINS = {
    "0-50": (0.0, 50.0),
    "50-100": (50.0, 100.0),
    "100-150": (100.0, 150.0),
    "150-200": (150.0, 200.0),
    "200-inf": (200.0, float("inf")),
}
SCENARIOS = ("occluded", "truncated", "blurred", "small", "flicker")


def distance_subsets(records: Sequence[ImageRecord]):
    """``(group, bin, records)`` for each bin of :data:`DISTANCE_BINS` (group ``by_distance``)
    :data:`RANGE_BINS` (``by_range``) and :data:`REACH_BINS` (``by_reach``), the records
    restricted to the lights in the bin."""
    for group, bins in (("by_distance", DISTANCE_BINS), ("by_range", RANGE_BINS), ("by_reach", REACH_BINS)):
        for name, (lo, hi) in bins.items():

            def in_bin(r, lo=lo, hi=hi):
                d = np.asarray(r.gt_attrs.get("distance_m", np.full(len(r.gt_labels), np.nan)), dtype=np.float64)
                return (d >= lo) & (d < hi)

            yield group, name, restrict_gt(records, in_bin)


def breakdowns(records: Sequence[ImageRecord], num_states: int, state_names: Sequence[str]) -> dict:
    """Metrics by distance bin, by scenario flag and by image condition.

    Returns ``{"by_distance": {"0-20", "20-50", "50-100"}, "by_range": {"0-100", "100-inf"},
    "by_reach": {"0-50", "50-100", "100-150", "150-200", "200-inf"},
    "by_scenario": {"occluded", "truncated", "blurred", "small", "flicker"}, "by_condition":
    {...}}``, each value an :func:`evaluate` dict (None-valued metrics where the subset is empty).
    """
    ev = lambda recs: evaluate(recs, num_states, state_names=state_names)  # noqa: E731
    out = {"by_distance": {}, "by_range": {}, "by_reach": {}, "by_scenario": {}, "by_condition": {}}
    for group, name, recs in distance_subsets(records):
        out[group][name] = ev(recs)
    for flag in SCENARIOS:
        out["by_scenario"][flag] = ev(
            restrict_gt(
                records, lambda r, f=flag: np.asarray(r.gt_attrs.get(f, np.zeros(len(r.gt_labels), bool)), dtype=bool)
            )
        )
    conds: dict[str, Callable[[ImageRecord], bool]] = {
        "day": lambda r: r.conditions.get("night") is False,
        "night": lambda r: bool(r.conditions.get("night")),
        "glare": lambda r: bool(r.conditions.get("glare")),
        "overexposed": lambda r: bool(r.conditions.get("overexposed")),
    }
    modes = sorted({str(r.conditions["exposure_mode"]) for r in records if "exposure_mode" in r.conditions})
    for mode in modes:
        conds[f"exposure_{mode}"] = lambda r, m=mode: str(r.conditions.get("exposure_mode")) == m
    weathers = sorted({str(r.conditions["weather"]) for r in records if "weather" in r.conditions})
    for w in weathers:
        conds[f"weather_{w}"] = lambda r, w=w: str(r.conditions.get("weather")) == w
    for name, fn in conds.items():
        out["by_condition"][name] = ev(restrict_images(records, fn))
    return out
