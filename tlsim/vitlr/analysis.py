"""Where a detector's errors come from: each miss and each false positive gets one cause.

mAP says how much is lost; this says why, so a training recipe can aim at the cause. At one
score threshold (the evaluation uses the best-F1 one), detections are first matched as in
:func:`tlsim.vitlr.metrics.match_assignment` (per state, greedy by score, IoU >= 0.5; ignore
regions absorb detections). Then, in this order of precedence:

Each **light that no detection of its state matched** (a false negative) is

* ``state``: a detection of another state overlaps it at IoU >= 0.5 (the box was found, the
  colour was wrong);
* ``low_score``: a detection of its state overlaps it at IoU >= 0.5 but scores under the
  threshold (found and read right, not confidently enough);
* ``localization``: some detection overlaps it at ``loc_iou`` <= IoU < 0.5 (found, badly boxed);
* ``missed``: nothing overlaps it at ``loc_iou`` or more.

Each **unmatched detection** (a false positive) is

* ``duplicate``: IoU >= 0.5 with a light of its state that a higher-scored detection took;
* ``state``: IoU >= 0.5 with a light of another state;
* ``localization``: ``loc_iou`` <= IoU < 0.5 with some light;
* ``background``: none of these (a detection on nothing).

The **confusion** table counts, for every light with a detection at IoU >= 0.5, its state
against the state of the highest-scored such detection.

Counts over subsets use the breakdown records of :func:`tlsim.vitlr.metrics.restrict_gt`,
so the lights outside a subset are ignore regions there, as in the mAP breakdowns.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Sequence

import numpy as np

from tlsim.vitlr.metrics import SCENARIOS, ImageRecord, _iou, distance_subsets, match_assignment

GT_CAUSES = ("correct", "state", "low_score", "localization", "missed")
FP_CAUSES = ("duplicate", "state", "localization", "background")


def _above(rec: ImageRecord, threshold: float) -> ImageRecord:
    keep = rec.det_scores >= threshold
    return replace(rec, det_boxes=rec.det_boxes[keep], det_labels=rec.det_labels[keep], det_scores=rec.det_scores[keep])


def _image_causes(rec: ImageRecord, num_states: int, threshold: float, iou_thr: float, loc_iou: float, max_dets: int):
    """(gt cause per light, fp causes list, [(gt state, predicted state)], (D, G) IoU of every
    detection, of any score, with every light) of one image."""
    above = rec.det_scores >= threshold
    iou_all = _iou(
        rec.det_boxes.reshape(-1, 4).astype(np.float64),
        rec.gt_boxes.reshape(-1, 4).astype(np.float64),
        np.zeros(len(rec.gt_labels), dtype=bool),
    )  # (D, G), every detection
    iou, iou_below = iou_all[above], iou_all[~above]
    below_labels = rec.det_labels[~above]
    rec = _above(rec, threshold)
    n_gt, n_det = len(rec.gt_labels), len(rec.det_labels)
    # The metric's own matching, state by state, decides TP / ignored / FP.
    matched_gt = np.zeros(n_gt, dtype=bool)
    det_tp = np.zeros(n_det, dtype=bool)
    det_ign = np.ones(n_det, dtype=bool)  # past max_dets the metric never sees a detection
    for c in range(num_states):
        m = match_assignment(rec, c, iou_thr, max_dets)
        det_ign[m.order] = m.ignored
        det_tp[m.order] = m.gt_index >= 0
        matched_gt[m.gt_index[m.gt_index >= 0]] = True

    gt_cause = []
    for g in range(n_gt):
        col = iou[:, g]
        if matched_gt[g]:
            gt_cause.append("correct")
        elif ((col >= iou_thr) & (rec.det_labels != rec.gt_labels[g])).any():
            gt_cause.append("state")
        elif ((iou_below[:, g] >= iou_thr) & (below_labels == rec.gt_labels[g])).any():
            gt_cause.append("low_score")
        elif (col >= loc_iou).any():
            gt_cause.append("localization")
        else:
            gt_cause.append("missed")

    fp = []
    for d in np.nonzero(~det_tp & ~det_ign)[0]:
        row = iou[d]
        same = rec.gt_labels == rec.det_labels[d]
        if (row[same] >= iou_thr).any():
            fp.append("duplicate")
        elif (row[~same] >= iou_thr).any():
            fp.append("state")
        elif (row >= loc_iou).any():
            fp.append("localization")
        else:
            fp.append("background")

    pairs = []
    for g in range(n_gt):
        hits = np.nonzero(iou[:, g] >= iou_thr)[0]
        if len(hits):
            best = hits[np.argmax(rec.det_scores[hits])]
            pairs.append((int(rec.gt_labels[g]), int(rec.det_labels[best])))
    return gt_cause, fp, pairs, iou_all


def count_errors(
    records: Sequence[ImageRecord],
    num_states: int,
    threshold: float,
    state_names: Sequence[str] | None = None,
    iou_thr: float = 0.5,
    loc_iou: float = 0.1,
    max_dets: int = 100,
) -> dict:
    """Cause counts over ``records`` at score ``threshold``.

    Returns ``{"gt": {cause: n for GT_CAUSES}, "fp": {cause: n for FP_CAUSES}, "n_gt", "n_fp"}``,
    plus ``"confusion": {true state: {predicted state: n}}`` when ``state_names`` is given: the
    lights that a detection overlaps at IoU >= ``iou_thr``, against the highest-scored such
    detection's state.
    """
    gt = dict.fromkeys(GT_CAUSES, 0)
    fp = dict.fromkeys(FP_CAUSES, 0)
    names = list(state_names) if state_names is not None else None
    table = {t: dict.fromkeys(names, 0) for t in names} if names else None
    for rec in records:
        g, f, pairs, _ = _image_causes(rec, num_states, threshold, iou_thr, loc_iou, max_dets)
        for c in g:
            gt[c] += 1
        for c in f:
            fp[c] += 1
        if table is not None:
            for t, p in pairs:
                table[names[t]][names[p]] += 1
    out = {"gt": gt, "fp": fp, "n_gt": sum(gt.values()), "n_fp": sum(fp.values())}
    if table is not None:
        out["confusion"] = table
    return out


def error_report(records: Sequence[ImageRecord], num_states: int, state_names: Sequence[str], threshold: float) -> dict:
    """The evaluation JSON's ``errors`` block: causes overall (with the state confusion) and per
    distance / range bin, at ``threshold`` (the evaluation uses the overall best-F1 one)."""
    out = {"threshold": float(threshold), "all": count_errors(records, num_states, threshold, state_names)}
    for group, name, recs in distance_subsets(records):
        out.setdefault(group, {})[name] = count_errors(recs, num_states, threshold)
    return out


#: Columns of :func:`light_rows`, in order (the ``--lights`` CSV of ``evaluate``).
LIGHT_COLUMNS = (
    "image_id",
    "light",
    "state",
    "cause",
    "distance_m",
    "box_w_px",
    "box_h_px",
    *SCENARIOS,
    "best_iou",
    "best_iou_state",
    "best_iou_score",
    "state_score",
)


def light_rows(
    records: Sequence[ImageRecord],
    num_states: int,
    state_names: Sequence[str],
    threshold: float,
    iou_thr: float = 0.5,
    loc_iou: float = 0.1,
    max_dets: int = 100,
) -> list[dict]:
    """One row per ground-truth light of ``records``: what happened to it at ``threshold``.

    Keys are :data:`LIGHT_COLUMNS`: ``cause`` is its :data:`GT_CAUSES` entry (as counted by
    :func:`count_errors`); ``best_iou`` the highest IoU of any detection (of any score, any
    state) with it, and ``best_iou_state`` / ``best_iou_score`` that detection's state and score
    (empty when none overlaps); ``state_score`` the highest score of a detection of the light's
    own state at IoU >= ``iou_thr`` (empty when none), the score that decides a ``low_score``
    light. Flags and ``distance_m`` come from the record's ``gt_attrs`` (empty when absent).
    """
    names = list(state_names)
    rows = []
    for rec in records:
        causes, _, _, iou = _image_causes(rec, num_states, threshold, iou_thr, loc_iou, max_dets)
        gt = rec.gt_boxes.reshape(-1, 4).astype(np.float64)
        for g, cause in enumerate(causes):
            attr = {k: np.asarray(v).reshape(-1)[g] for k, v in rec.gt_attrs.items()}
            row = {
                "image_id": int(rec.image_id),
                "light": g,
                "state": names[int(rec.gt_labels[g])],
                "cause": cause,
                "distance_m": "" if "distance_m" not in attr else round(float(attr["distance_m"]), 2),
                "box_w_px": round(float(gt[g, 2] - gt[g, 0]), 1),
                "box_h_px": round(float(gt[g, 3] - gt[g, 1]), 1),
            }
            for f in SCENARIOS:
                row[f] = "" if f not in attr else int(bool(attr[f]))
            col = iou[:, g]  # (D,), empty when the image has no detection
            if len(col) and col.max() > 0:
                d = int(np.argmax(col))
                row.update(
                    best_iou=round(float(col[d]), 3),
                    best_iou_state=names[int(rec.det_labels[d])],
                    best_iou_score=round(float(rec.det_scores[d]), 4),
                )
            else:
                row.update(best_iou="", best_iou_state="", best_iou_score="")
            own = (col >= iou_thr) & (rec.det_labels == rec.gt_labels[g])
            row["state_score"] = round(float(rec.det_scores[own].max()), 4) if own.any() else ""
            rows.append(row)
    return rows
