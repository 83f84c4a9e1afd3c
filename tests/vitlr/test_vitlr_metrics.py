"""mAP@0.5 and P/R/F1: hand cases, and a cross-check against pycocotools on the same predictions."""

import contextlib
import io

import numpy as np
import pytest

from tlsim.vitlr.metrics import ImageRecord, best_f1, breakdowns, evaluate, restrict_gt


def rec(i, gt=(), labels=(), ign=(), det=(), dl=(), ds=(), **attrs):
    return ImageRecord(
        i,
        np.array(gt, float).reshape(-1, 4),
        np.array(labels, int),
        np.array(ign, float).reshape(-1, 4),
        np.array(det, float).reshape(-1, 4),
        np.array(dl, int),
        np.array(ds, float),
        {k: np.asarray(v) for k, v in attrs.items()},
        {},
    )


BOX_A, BOX_B = [10, 10, 20, 40], [50, 10, 60, 40]


def test_perfect_detections():
    r = [rec(0, [BOX_A, BOX_B], [0, 2], det=[BOX_A, BOX_B], dl=[0, 2], ds=[0.9, 0.8])]
    m = evaluate(r, 4, state_names="rygo")
    assert m["map50"] == pytest.approx(1.0) and m["ap"]["y"] is None and m["ap"]["o"] is None
    assert (m["precision"], m["recall"], m["f1"]) == (1.0, 1.0, 1.0)


def test_wrong_state_is_a_false_positive_and_a_miss():
    r = [rec(0, [BOX_A, BOX_B], [0, 2], det=[BOX_A, BOX_B], dl=[0, 1], ds=[0.9, 0.8])]
    m = evaluate(r, 4)
    assert m["ap"]["0"] == pytest.approx(1.0) and m["ap"]["2"] == pytest.approx(0.0)
    assert m["map50"] == pytest.approx(0.5)
    assert m["precision"] == pytest.approx(1.0) and m["recall"] == pytest.approx(0.5)  # best F1 cuts the FP off


def test_ignore_regions_and_duplicates():
    # a detection on an ignore region is neither TP nor FP; a duplicate is an FP
    r = [rec(0, [BOX_A], [0], ign=[BOX_B], det=[BOX_A, BOX_B, [11, 10, 21, 40]], dl=[0, 0, 0], ds=[0.9, 0.8, 0.7])]
    m = evaluate(r, 4)
    assert m["map50"] == pytest.approx(1.0) and m["n_dets"] == 2
    assert best_f1(np.array([0.9, 0.7]), np.array([True, False]), 1) == (1.0, 1.0, 1.0, 0.9)


def test_101_point_interpolation():
    # 2 GT; detections TP (0.9), FP (0.8), TP (0.7): precision envelope 1 up to recall 0.5, then 2/3
    boxes = [[0, 0, 10, 10], [20, 0, 30, 10]]
    r = [rec(0, boxes, [0, 0], det=[boxes[0], [50, 50, 60, 60], boxes[1]], dl=[0, 0, 0], ds=[0.9, 0.8, 0.7])]
    want = (51 * 1.0 + 50 * (2 / 3)) / 101  # recall thresholds 0..0.5 -> 1, 0.51..1 -> 2/3
    assert evaluate(r, 1)["map50"] == pytest.approx(want)


def test_restrict_gt_turns_the_rest_into_ignore_regions():
    r = [
        rec(0, [BOX_A, BOX_B], [0, 0], det=[BOX_B], dl=[0], ds=[0.9], distance_m=[10.0, 60.0]),
        rec(1, [BOX_A], [0], det=[], distance_m=[70.0]),
    ]
    near = restrict_gt(r, lambda x: x.gt_attrs["distance_m"] < 20)
    assert len(near) == 1 and len(near[0].gt_boxes) == 1 and len(near[0].ignore_boxes) == 1
    m = evaluate(near, 1)
    assert m["map50"] == pytest.approx(0.0) and m["n_dets"] == 0  # the far detection is ignored, the near light missed
    out = breakdowns(r, 1, ["red"])
    assert out["by_distance"]["50-100"]["recall"] == pytest.approx(0.5) and out["by_distance"]["20-50"]["map50"] is None
    # the two ranges: the 10 m and 60 m lights within 100 m (one found), nothing beyond
    assert out["by_range"]["0-100"]["n_gt"] == 3 and out["by_range"]["0-100"]["recall"] == pytest.approx(1 / 3)
    assert out["by_range"]["100-inf"]["map50"] is None
    # the rig's 50 m bins: the 10 m light in 0-50, the two 60-70 m ones in 50-100
    assert list(out["by_reach"]) == ["0-50", "50-100", "100-150", "150-200", "200-inf"]
    assert out["by_reach"]["0-50"]["n_gt"] == 1 and out["by_reach"]["50-100"]["n_gt"] == 2
    assert out["by_reach"]["50-100"]["recall"] == pytest.approx(0.5) and out["by_reach"]["150-200"]["map50"] is None


def _random_records(seed, n_images=25, n_states=4):
    rng = np.random.default_rng(seed)
    records = []
    for i in range(n_images):
        k = rng.integers(0, 6)
        xy = rng.uniform(0, 600, (k, 2))
        wh = rng.uniform(3, 30, (k, 2)) * [1, 2.2]
        gt = np.concatenate([xy, xy + wh], 1)
        labels = rng.integers(0, n_states, k)
        j = rng.integers(0, 3)
        ixy = rng.uniform(0, 600, (j, 2))
        ign = np.concatenate([ixy, ixy + rng.uniform(4, 40, (j, 2))], 1)
        dets, dl = [], []
        for b, l in zip(np.concatenate([gt, ign]), np.concatenate([labels, rng.integers(0, n_states, j)])):
            for _ in range(rng.integers(0, 3)):  # misses, hits and duplicates, loose and tight
                jitter = rng.normal(0, 0.12, 4) * (b[2:] - b[:2]).repeat(2)
                d = b + jitter
                d[2:] = np.maximum(d[2:], d[:2] + 1)
                dets.append(d)
                dl.append(l if rng.random() < 0.8 else rng.integers(0, n_states))
        for _ in range(rng.integers(0, 4)):  # background false positives
            p = rng.uniform(0, 600, 2)
            dets.append(np.r_[p, p + rng.uniform(3, 30, 2)])
            dl.append(rng.integers(0, n_states))
        dets = np.array(dets, float).reshape(-1, 4)
        records.append(ImageRecord(i + 1, gt, labels, ign, dets, np.array(dl, int), rng.random(len(dets))))
    return records


def _coco_map50(records, n_states):
    from pycocotools.coco import COCO
    from pycocotools.cocoeval import COCOeval

    images, anns, dets = [], [], []
    aid = 1
    for r in records:
        images.append({"id": r.image_id, "width": 640, "height": 640})
        for b, l in zip(r.gt_boxes, r.gt_labels):
            anns.append(
                {
                    "id": aid,
                    "image_id": r.image_id,
                    "category_id": int(l) + 1,
                    "iscrowd": 0,
                    "bbox": [b[0], b[1], b[2] - b[0], b[3] - b[1]],
                    "area": (b[2] - b[0]) * (b[3] - b[1]),
                }
            )
            aid += 1
        for b in r.ignore_boxes:  # an ignore region is a crowd box of every state
            for c in range(n_states):
                anns.append(
                    {
                        "id": aid,
                        "image_id": r.image_id,
                        "category_id": c + 1,
                        "iscrowd": 1,
                        "bbox": [b[0], b[1], b[2] - b[0], b[3] - b[1]],
                        "area": (b[2] - b[0]) * (b[3] - b[1]),
                    }
                )
                aid += 1
        for b, l, s in zip(r.det_boxes, r.det_labels, r.det_scores):
            dets.append(
                {
                    "image_id": r.image_id,
                    "category_id": int(l) + 1,
                    "score": float(s),
                    "bbox": [b[0], b[1], b[2] - b[0], b[3] - b[1]],
                }
            )
    gt = COCO()
    gt.dataset = {
        "images": images,
        "annotations": anns,
        "categories": [{"id": c + 1, "name": str(c)} for c in range(n_states)],
    }
    with contextlib.redirect_stdout(io.StringIO()):
        gt.createIndex()
        dt = gt.loadRes(dets)
        ev = COCOeval(gt, dt, "bbox")
        ev.params.iouThrs = np.array([0.5])
        ev.params.maxDets = [1, 10, 100]
        ev.evaluate()
        ev.accumulate()
    prec = ev.eval["precision"][0, :, :, 0, -1]  # (recall thresholds, categories) at area all, 100 dets
    per_cat = [prec[:, k].mean() for k in range(n_states) if (prec[:, k] > -1).all()]
    return float(np.mean(per_cat)), per_cat


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_map_equals_pycocotools(seed):
    records = _random_records(seed)
    ours = evaluate(records, 4)
    coco, per_cat = _coco_map50(records, 4)
    assert ours["map50"] == pytest.approx(coco, abs=1e-9)
    assert [v for v in ours["ap"].values() if v is not None] == pytest.approx(per_cat, abs=1e-9)
    assert 0.1 < ours["map50"] < 0.95  # the case is neither trivial nor hopeless
    assert ours["n_dets"] < sum(len(r.det_scores) for r in records)  # and some detections hit ignore regions
