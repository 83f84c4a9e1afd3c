"""The error breakdown: every miss and false positive gets the cause its definition names."""

import numpy as np
import pytest

from tlsim.vitlr.analysis import LIGHT_COLUMNS, count_errors, error_report, light_rows
from tlsim.vitlr.metrics import ImageRecord, evaluate

A, B, C = [10, 10, 20, 40], [50, 10, 60, 40], [100, 10, 110, 40]
SHIFTED_A = [14, 10, 24, 40]  # IoU with A = 6/14 = 0.43: found, badly boxed
FAR_FROM_ALL = [300, 300, 310, 330]


def rec(gt=(), labels=(), det=(), dl=(), ds=(), ign=(), dist=None):
    gt_b = np.array(gt, float).reshape(-1, 4)
    attrs = {"distance_m": np.asarray(dist if dist is not None else [10.0] * len(gt_b), float)}
    return ImageRecord(
        0,
        gt_b,
        np.array(labels, int),
        np.array(ign, float).reshape(-1, 4),
        np.array(det, float).reshape(-1, 4),
        np.array(dl, int),
        np.array(ds, float),
        attrs,
        {},
    )


def test_each_light_and_false_positive_gets_its_cause():
    r = rec(
        gt=[A, B, C],
        labels=[0, 2, 1],
        det=[A, A, B, SHIFTED_A, FAR_FROM_ALL],
        dl=[0, 0, 0, 3, 1],
        ds=[0.9, 0.8, 0.7, 0.6, 0.5],
    )
    e = count_errors([r], 4, threshold=0.1)
    # A is found (red); B has only a red detection on it (green light: wrong state); C is missed.
    assert e["gt"] == {"correct": 1, "state": 1, "low_score": 0, "localization": 0, "missed": 1}
    # second red on A: duplicate; red on B: wrong state; off near A: badly boxed; the far one: background
    assert e["fp"] == {"duplicate": 1, "state": 1, "localization": 1, "background": 1}
    assert (e["n_gt"], e["n_fp"]) == (3, 4)


def test_the_threshold_drops_detections_before_the_causes():
    r = rec(gt=[A, B], labels=[0, 0], det=[A, SHIFTED_A], dl=[0, 0], ds=[0.9, 0.2])
    low = count_errors([r], 4, threshold=0.1)
    assert low["gt"]["correct"] == 1 and low["fp"]["localization"] == 1
    high = count_errors([r], 4, threshold=0.5)
    assert high["gt"] == {"correct": 1, "state": 0, "low_score": 0, "localization": 0, "missed": 1}
    assert high["n_fp"] == 0


def test_a_right_answer_under_the_threshold_is_a_low_score():
    r = rec(gt=[A, B], labels=[0, 2], det=[A, B, B], dl=[0, 2, 1], ds=[0.3, 0.3, 0.6])
    e = count_errors([r], 4, threshold=0.5)
    # A: only its own red, under the threshold; B: a confident yellow outranks the quiet green
    assert e["gt"] == {"correct": 0, "state": 1, "low_score": 1, "localization": 0, "missed": 0}
    assert e["fp"]["state"] == 1


def test_a_badly_boxed_light_and_ignore_regions():
    r = rec(gt=[A], labels=[2], det=[SHIFTED_A, B], dl=[2, 2], ds=[0.9, 0.8], ign=[B])
    e = count_errors([r], 4, threshold=0.1)
    assert e["gt"]["localization"] == 1
    assert e["fp"] == {"duplicate": 0, "state": 0, "localization": 1, "background": 0}  # the one on B is ignored


def test_counts_agree_with_the_metric_at_the_same_threshold():
    """Correct lights are the metric's true positives; all the rest of the detections are its FPs."""
    rng = np.random.default_rng(3)
    recs = []
    for _ in range(30):
        k = int(rng.integers(1, 5))
        xy = rng.uniform(0, 400, (k, 2))
        gt = np.concatenate([xy, xy + rng.uniform(8, 40, (k, 2))], 1)
        det = np.concatenate([gt + rng.normal(0, 3, gt.shape), rng.uniform(0, 400, (3, 2)).repeat(2, 1) + [0, 0, 9, 9]])
        recs.append(
            rec(
                gt=gt,
                labels=rng.integers(0, 4, k),
                det=det,
                dl=rng.integers(0, 4, len(det)),
                ds=rng.uniform(0, 1, len(det)),
                dist=rng.uniform(0, 150, k),
            )
        )
    m = evaluate(recs, 4)
    e = count_errors(recs, 4, threshold=m["score_threshold"])
    tp = round(m["recall"] * m["n_gt"])
    assert e["gt"]["correct"] == tp and e["n_gt"] == m["n_gt"]
    assert e["n_fp"] == pytest.approx(tp / m["precision"] - tp, abs=0.5)


def test_report_bins_and_confusion():
    r = rec(gt=[A, B], labels=[0, 3], det=[A, B], dl=[0, 2], ds=[0.9, 0.8], dist=[10.0, 120.0])
    rep = error_report([r], 4, ["red", "yellow", "green", "off"], threshold=0.5)
    assert rep["by_distance"]["0-20"]["gt"]["correct"] == 1 and rep["by_distance"]["0-20"]["n_fp"] == 0
    assert rep["by_range"]["100-inf"]["gt"]["state"] == 1
    assert rep["by_distance"]["50-100"]["n_gt"] == 0
    conf = rep["all"]["confusion"]
    assert (
        conf["red"]["red"] == 1
        and conf["off"]["green"] == 1
        and sum(map(sum, (v.values() for v in conf.values()))) == 2
    )


def test_light_rows_name_each_lights_cause_overlap_and_scores():
    r = rec(
        gt=[A, B, C],
        labels=[0, 2, 1],
        det=[A, B, B, SHIFTED_A],
        dl=[0, 2, 1, 3],
        ds=[0.9, 0.3, 0.6, 0.05],
        dist=[8.0, 30.0, 140.0],
    )
    r.gt_attrs["occluded"] = np.array([False, True, False])
    rows = light_rows([r], 4, ["red", "yellow", "green", "off"], threshold=0.5)
    assert [tuple(row) for row in rows] == [LIGHT_COLUMNS] * 3
    a, b, c = rows
    assert (a["cause"], a["state"], a["best_iou"], a["best_iou_state"], a["state_score"]) == (
        "correct",
        "red",
        1.0,
        "red",
        0.9,
    )
    # B: a confident yellow and a quiet green overlap it; the green's score is the one that failed
    assert (b["cause"], b["best_iou_score"] in (0.3, 0.6), b["state_score"], b["occluded"]) == ("state", True, 0.3, 1)
    assert (c["cause"], c["best_iou"], c["state_score"], c["distance_m"]) == ("missed", "", "", 140.0)
    assert (a["box_w_px"], a["box_h_px"]) == (10.0, 30.0) and a["truncated"] == ""
    # the causes are the ones count_errors counts
    counted = count_errors([r], 4, threshold=0.5)["gt"]
    assert {k: sum(row["cause"] == k for row in rows) for k in counted} == counted
