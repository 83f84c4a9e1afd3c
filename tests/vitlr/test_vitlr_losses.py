"""Focal loss, CIoU, GIoU and the Hungarian matcher against hand-computed values."""

import math

import pytest
import torch

from tlsim.vitlr.losses import (
    LossConfig,
    VitlrLoss,
    ciou,
    dense_assign,
    hungarian_match,
    pairwise_giou,
    pairwise_iou,
    sigmoid_focal_loss,
    xyxy_to_cxcywh,
)


def test_focal_loss_matches_lin_et_al():
    # FL(p_t) = -a_t (1 - p_t)^g log(p_t), p = sigmoid(x)
    x = torch.tensor([0.0, 0.0, math.log(3.0), math.log(3.0)])
    y = torch.tensor([1.0, 0.0, 1.0, 0.0])
    got = sigmoid_focal_loss(x, y, alpha=0.25, gamma=2.0)
    want = [
        0.25 * 0.5**2 * math.log(2.0),  # p = 0.5, positive
        0.75 * 0.5**2 * math.log(2.0),  # p = 0.5, negative: p_t = 0.5, a_t = 0.75
        0.25 * 0.25**2 * -math.log(0.75),  # p = 0.75, positive
        0.75 * 0.75**2 * -math.log(0.25),  # p = 0.75, negative: p_t = 0.25
    ]
    assert got.tolist() == pytest.approx(want, rel=1e-5)


def test_focal_loss_reduces_to_cross_entropy():
    x = torch.tensor([0.3, -1.2])
    y = torch.tensor([1.0, 0.0])
    got = sigmoid_focal_loss(x, y, alpha=-1, gamma=0.0)
    p = torch.sigmoid(x)
    assert got.tolist() == pytest.approx([-math.log(p[0]), -math.log(1 - p[1])], rel=1e-6)


def test_ciou_centre_distance_term():
    # Two 2x2 squares shifted by 1: IoU = 2/6, rho^2 = 1, enclosing 3x2 -> c^2 = 13, v = 0.
    got = ciou(torch.tensor([[0.0, 0.0, 2.0, 2.0]]), torch.tensor([[1.0, 0.0, 3.0, 2.0]]))
    assert got.item() == pytest.approx(1 / 3 - 1 / 13, rel=1e-6)


def test_ciou_aspect_ratio_term():
    # pred 2x4, target 4x4 sharing the corner: IoU = 8/16, rho^2 = 1, c^2 = 32,
    # v = 4/pi^2 (atan(4/4) - atan(2/4))^2, alpha = v / ((1 - IoU) + v).
    pred, target = torch.tensor([[0.0, 0.0, 2.0, 4.0]]), torch.tensor([[0.0, 0.0, 4.0, 4.0]])
    iou = 0.5
    v = 4 / math.pi**2 * (math.atan(1.0) - math.atan(0.5)) ** 2
    alpha = v / ((1 - iou) + v)
    assert ciou(pred, target).item() == pytest.approx(iou - 1 / 32 - alpha * v, rel=1e-6)
    assert ciou(target, target).item() == pytest.approx(1.0, abs=1e-6)


def test_ciou_alpha_is_not_differentiated():
    pred = torch.tensor([[0.0, 0.0, 2.0, 4.0]], requires_grad=True)
    target = torch.tensor([[0.0, 0.0, 4.0, 4.0]])
    (1 - ciou(pred, target)).sum().backward()
    assert torch.isfinite(pred.grad).all() and pred.grad.abs().sum() > 0


def test_iou_and_giou():
    a = torch.tensor([[0.0, 0.0, 1.0, 1.0]])
    b = torch.tensor([[2.0, 0.0, 3.0, 1.0], [0.0, 0.0, 1.0, 2.0]])
    iou, _ = pairwise_iou(a, b)
    assert iou.tolist()[0] == pytest.approx([0.0, 0.5])
    # disjoint: hull 3x1 = 3, union 2 -> GIoU = 0 - 1/3
    assert pairwise_giou(a, b).tolist()[0] == pytest.approx([-1 / 3, 0.5])


def test_hungarian_matches_nearest_queries():
    cfg = LossConfig()
    pred = torch.tensor([[0.2, 0.2, 0.05, 0.1], [0.8, 0.5, 0.05, 0.1], [0.5, 0.9, 0.05, 0.1]])
    logits = torch.zeros(3, 5)
    gt = torch.tensor([[0.5, 0.88, 0.05, 0.1], [0.21, 0.2, 0.05, 0.1]])
    q, g = hungarian_match(pred, logits, gt, torch.tensor([0, 2]), cfg)
    assert dict(zip(g.tolist(), q.tolist())) == {0: 2, 1: 0}


def _outputs(m=4, l=4):
    boxes = torch.tensor(
        [[[0.25, 0.25, 0.1, 0.2], [0.75, 0.25, 0.1, 0.2], [0.25, 0.75, 0.1, 0.2], [0.75, 0.75, 0.1, 0.2]]],
        requires_grad=True,
    )
    logits = torch.zeros(1, m, l + 1, requires_grad=True)
    return boxes, logits


def test_loss_gradients_and_ignore_regions():
    crit = VitlrLoss(LossConfig(), num_states=4)
    size = (100, 100)
    boxes, logits = _outputs()
    gt = {"boxes": torch.tensor([[22.0, 16.0, 31.0, 35.0]]), "labels": torch.tensor([1]), "ignore": torch.zeros(0, 4)}
    loss, parts = crit((boxes, logits), [gt], size)
    loss.backward()
    assert loss.item() > 0 and parts["num_gt"] == 1
    assert boxes.grad[0, 0].abs().sum() > 0  # the matched query's box is pulled
    assert boxes.grad[0, 1:].abs().sum() == 0  # unmatched boxes get no box loss
    # an ignore region on query 3 removes that query's classification loss
    boxes2, logits2 = _outputs()
    gt_ign = dict(gt, ignore=torch.tensor([[65.0, 60.0, 85.0, 90.0]]))
    loss2, _ = crit((boxes2, logits2), [gt_ign], size)
    loss2.backward()
    assert loss2.item() < loss.item()
    assert logits2.grad[0, 3].abs().sum() == 0 and logits2.grad[0, 2].abs().sum() > 0


def test_loss_without_ground_truth_is_finite():
    crit = VitlrLoss(LossConfig(), num_states=4)
    boxes, logits = _outputs()
    loss, _ = crit(
        [(boxes, logits), (boxes, logits)],
        [{"boxes": torch.zeros(0, 4), "labels": torch.zeros(0, dtype=torch.long), "ignore": torch.zeros(0, 4)}],
        (64, 64),
    )
    loss.backward()
    assert torch.isfinite(loss)


def test_box_format_roundtrip():
    b = torch.tensor([[1.0, 2.0, 5.0, 10.0]])
    assert xyxy_to_cxcywh(b).tolist() == [[3.0, 6.0, 4.0, 8.0]]


def test_dense_assignment_centre_sampling():
    ys, xs = torch.meshgrid(torch.arange(6.0), torch.arange(8.0), indexing="ij")
    centres = (torch.stack([xs.reshape(-1), ys.reshape(-1)], 1) + 0.5) * 8  # stride-8 cells of a 64 x 48 map
    small, big = [18.0, 14.0, 22.0, 26.0], [0.0, 0.0, 60.0, 44.0]  # a 4 x 12 px light at (20, 20)
    pos, owner = dense_assign(centres, torch.tensor([small, big]), radius=12.0)
    cells = {(int(c[1] // 8), int(c[0] // 8)) for c in centres[pos & (owner == 0)]}
    assert cells == {(r, c) for r in (1, 2, 3) for c in (1, 2, 3)}  # the 3 x 3 cells around (20, 20)
    assert pos.sum() > 9 and (owner[pos] == 1).sum() == pos.sum() - 9  # the big box keeps the rest


def test_dense_loss_runs_and_is_optional():
    crit = VitlrLoss(LossConfig(), num_states=4)
    boxes, logits = _outputs()
    dense = (torch.full((1, 48, 4), 0.1, requires_grad=True), torch.zeros(1, 48, 4, requires_grad=True))
    gt = {"boxes": torch.tensor([[18.0, 14.0, 22.0, 26.0]]), "labels": torch.tensor([1]), "ignore": torch.zeros(0, 4)}
    loss, parts = crit({"layers": [(boxes, logits)], "dense": dense}, [gt], (64, 48))
    loss.backward()
    assert parts["dense"] > 0 and dense[1].grad.abs().sum() > 0
    loss0, parts0 = VitlrLoss(LossConfig(dense_weight=0), 4)(
        {"layers": [(boxes, logits)], "dense": dense}, [gt], (64, 48)
    )
    assert "dense" not in parts0 and loss0 < loss
