"""ViTLR training loss: Hungarian matching, sigmoid focal loss on states, CIoU (+ L1) on boxes.

Paper eq. 7: ``L = L_focal + lambda * L_CIoU``. We add an L1 term on the normalised boxes
(DETR's), weighted by :attr:`LossConfig.l1_weight` (set it to 0 to drop it): with 3-30 px boxes
the CIoU of a freshly initialised query is often 0, and then only CIoU's centre-distance term
pulls; L1 pulls width and height too from the first step. The auxiliary loss of every decoder
layer (DETR) is on by default.

Definitions (checked by hand-computed cases in ``tests/vitlr/test_vitlr_losses.py``):

* Focal loss (Lin et al. 2017, eq. 5), per logit ``x`` with label ``y in {0, 1}``::

      p = sigmoid(x),  p_t = p if y == 1 else 1 - p,  a_t = alpha if y == 1 else 1 - alpha
      FL = -a_t (1 - p_t) ** gamma * log(p_t)

  summed over all queries and all l + 1 logits (one-hot targets; an unmatched query's target
  is the no-object logit) and divided by the number of ground-truth boxes.
* CIoU (Zheng et al. 2020, "Distance-IoU Loss", eqs. 9-11), computed in pixels so the aspect
  ratio is the real one::

      CIoU = IoU - rho^2 / c^2 - a v,   v = 4 / pi^2 (atan(w_gt / h_gt) - atan(w / h))^2,
      a = v / ((1 - IoU) + v),   L_CIoU = 1 - CIoU

  where rho is the distance of the box centres and c the diagonal of the smallest enclosing
  box; ``a`` is treated as a constant in the backward pass, as in the paper.
* Matching cost (per image, scipy ``linear_sum_assignment``): ``match_cls * focal cost of the
  true state + match_l1 * L1(cxcywh, normalised) - match_giou * GIoU``; the focal class cost
  is Deformable DETR's ``a (1 - p)^g (-log p) - (1 - a) p^g (-log(1 - p))``.

Auxiliary dense loss (``dense_weight``, on by default; our addition, not in the paper): a small
training-only head on the stride-8 encoder map is trained FCOS/YOLOX-style, every cell near a
light's centre a positive (focal + CIoU + L1 as above, normalised by the positives). One-to-one
matching gives each light a single query, i.e. one positive per light and step; the dense loss
gives every light ~9 positives and trains backbone and encoder for 3 px lights much sooner. The
head is not used at inference and not exported.

Ignore regions (lights below the visibility/size policy) are never matched; an unmatched query
whose predicted box lies mostly inside one (intersection over the predicted area >=
``ignore_iof``) gets no classification loss, so predicting such a light is neither rewarded nor
punished.

Box formats: ``cxcywh`` normalised to the input size, ``xyxy`` in pixels unless a name says
otherwise. Shapes are given per function.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from scipy.optimize import linear_sum_assignment

from tlsim.errors import ConfigError
from tlsim.vitlr.config import FEATURE_STRIDE

_EPS = 1e-7


@dataclass(frozen=True)
class LossConfig:
    """Weights of the loss and of the matching cost.

    Attributes:
        focal_alpha: alpha of the focal loss (weight of positives; < 0 disables it).
        focal_gamma: gamma of the focal loss (down-weights easy logits).
        cls_weight: weight of the focal term.
        ciou_weight: lambda, weight of the CIoU term.
        l1_weight: weight of the L1 term on normalised cxcywh (0 disables it).
        match_cls, match_l1, match_giou: weights of the matching cost.
        aux_loss: add the loss of every decoder layer, not only the last.
        ignore_iof: intersection-over-prediction above which an unmatched query overlapping an
            ignore region gets no classification loss.
        dense_weight: weight of the auxiliary dense loss on the encoder map (0 disables it).
        dense_radius: a stride-8 cell is a positive of the dense loss when its centre lies within
            this many cells of a light's centre (in x and in y).
    """

    focal_alpha: float = 0.25
    focal_gamma: float = 2.0
    cls_weight: float = 2.0
    ciou_weight: float = 2.0
    l1_weight: float = 5.0
    match_cls: float = 2.0
    match_l1: float = 5.0
    match_giou: float = 2.0
    aux_loss: bool = True
    ignore_iof: float = 0.5
    dense_weight: float = 1.0
    dense_radius: float = 1.5

    def __post_init__(self) -> None:
        if self.focal_gamma < 0 or self.focal_alpha > 1:
            raise ConfigError(
                f"loss config: focal_gamma={self.focal_gamma}, focal_alpha={self.focal_alpha}",
                "use gamma >= 0 and alpha <= 1 (alpha < 0 disables alpha weighting)",
            )
        if min(self.cls_weight, self.ciou_weight, self.l1_weight) < 0:
            raise ConfigError("loss config: a loss weight is negative", "use weights >= 0")


# -- boxes ---------------------------------------------------------------------------------------


def cxcywh_to_xyxy(b: torch.Tensor) -> torch.Tensor:
    """(..., 4) cx, cy, w, h -> (..., 4) x0, y0, x1, y1 (same units)."""
    cx, cy, w, h = b.unbind(-1)
    return torch.stack([cx - 0.5 * w, cy - 0.5 * h, cx + 0.5 * w, cy + 0.5 * h], dim=-1)


def xyxy_to_cxcywh(b: torch.Tensor) -> torch.Tensor:
    """(..., 4) x0, y0, x1, y1 -> (..., 4) cx, cy, w, h (same units)."""
    x0, y0, x1, y1 = b.unbind(-1)
    return torch.stack([(x0 + x1) * 0.5, (y0 + y1) * 0.5, x1 - x0, y1 - y0], dim=-1)


def box_area(b: torch.Tensor) -> torch.Tensor:
    """(..., 4) xyxy -> (...) area (0 for degenerate boxes)."""
    return (b[..., 2] - b[..., 0]).clamp(min=0) * (b[..., 3] - b[..., 1]).clamp(min=0)


def pairwise_iou(a: torch.Tensor, b: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """IoU and union of every pair: a (N, 4), b (M, 4) xyxy -> ((N, M), (N, M))."""
    lt = torch.max(a[:, None, :2], b[None, :, :2])
    rb = torch.min(a[:, None, 2:], b[None, :, 2:])
    inter = (rb - lt).clamp(min=0).prod(-1)
    union = box_area(a)[:, None] + box_area(b)[None, :] - inter
    return inter / union.clamp(min=_EPS), union


def pairwise_giou(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Generalized IoU (Rezatofighi et al. 2019) of every pair: (N, 4), (M, 4) xyxy -> (N, M)."""
    iou, union = pairwise_iou(a, b)
    lt = torch.min(a[:, None, :2], b[None, :, :2])
    rb = torch.max(a[:, None, 2:], b[None, :, 2:])
    hull = (rb - lt).clamp(min=0).prod(-1)
    return iou - (hull - union) / hull.clamp(min=_EPS)


def pairwise_iof(pred: torch.Tensor, regions: torch.Tensor) -> torch.Tensor:
    """Intersection over the first box's area: (N, 4), (M, 4) xyxy -> (N, M)."""
    lt = torch.max(pred[:, None, :2], regions[None, :, :2])
    rb = torch.min(pred[:, None, 2:], regions[None, :, 2:])
    inter = (rb - lt).clamp(min=0).prod(-1)
    return inter / box_area(pred)[:, None].clamp(min=_EPS)


def ciou(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Complete IoU of matched pairs (Zheng et al. 2020): (N, 4), (N, 4) xyxy pixels -> (N,).

    ``CIoU = IoU - rho^2 / c^2 - a v``; ``a`` is detached (a constant for the gradient).
    """
    x0 = torch.max(pred[:, 0], target[:, 0])
    y0 = torch.max(pred[:, 1], target[:, 1])
    x1 = torch.min(pred[:, 2], target[:, 2])
    y1 = torch.min(pred[:, 3], target[:, 3])
    inter = (x1 - x0).clamp(min=0) * (y1 - y0).clamp(min=0)
    wp, hp = pred[:, 2] - pred[:, 0], pred[:, 3] - pred[:, 1]
    wt, ht = target[:, 2] - target[:, 0], target[:, 3] - target[:, 1]
    union = wp * hp + wt * ht - inter
    iou = inter / union.clamp(min=_EPS)
    cw = torch.max(pred[:, 2], target[:, 2]) - torch.min(pred[:, 0], target[:, 0])
    ch = torch.max(pred[:, 3], target[:, 3]) - torch.min(pred[:, 1], target[:, 1])
    c2 = cw**2 + ch**2
    rho2 = ((pred[:, 0] + pred[:, 2]) - (target[:, 0] + target[:, 2])) ** 2 / 4 + (
        (pred[:, 1] + pred[:, 3]) - (target[:, 1] + target[:, 3])
    ) ** 2 / 4
    v = (4 / math.pi**2) * (torch.atan(wt / ht.clamp(min=_EPS)) - torch.atan(wp / hp.clamp(min=_EPS))) ** 2
    with torch.no_grad():
        alpha = v / ((1 - iou) + v).clamp(min=_EPS)
    return iou - rho2 / c2.clamp(min=_EPS) - alpha * v


def sigmoid_focal_loss(
    logits: torch.Tensor, targets: torch.Tensor, alpha: float = 0.25, gamma: float = 2.0
) -> torch.Tensor:
    """Elementwise sigmoid focal loss (Lin et al. 2017). logits, targets (...) -> loss (...).

    ``alpha < 0`` turns the alpha weighting off (a_t = 1).
    """
    p = torch.sigmoid(logits)
    ce = F.binary_cross_entropy_with_logits(logits, targets, reduction="none")
    p_t = p * targets + (1 - p) * (1 - targets)
    loss = ce * (1 - p_t) ** gamma
    if alpha >= 0:
        loss = loss * (alpha * targets + (1 - alpha) * (1 - targets))
    return loss


# -- matching ------------------------------------------------------------------------------------


@torch.no_grad()
def hungarian_match(
    pred_boxes: torch.Tensor,
    pred_logits: torch.Tensor,
    gt_boxes: torch.Tensor,
    gt_labels: torch.Tensor,
    cfg: LossConfig,
) -> tuple[np.ndarray, np.ndarray]:
    """One-to-one assignment of ground truth to queries for one image.

    Args:
        pred_boxes: (m, 4) normalised cxcywh.
        pred_logits: (m, l + 1).
        gt_boxes: (k, 4) normalised cxcywh.
        gt_labels: (k,) state indices in [0, l).
    Returns:
        (query indices, gt indices), two int arrays of length min(m, k).
    """
    if gt_boxes.shape[0] == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    p = torch.sigmoid(pred_logits[:, gt_labels].float())
    a, g = cfg.focal_alpha if cfg.focal_alpha >= 0 else 0.5, cfg.focal_gamma
    pos = a * (1 - p) ** g * (-(p + 1e-8).log())
    neg = (1 - a) * p**g * (-(1 - p + 1e-8).log())
    cost = cfg.match_cls * (pos - neg)
    cost = cost + cfg.match_l1 * torch.cdist(pred_boxes.float(), gt_boxes.float(), p=1)
    cost = cost - cfg.match_giou * pairwise_giou(cxcywh_to_xyxy(pred_boxes.float()), cxcywh_to_xyxy(gt_boxes.float()))
    rows, cols = linear_sum_assignment(cost.cpu().numpy())
    return rows.astype(np.int64), cols.astype(np.int64)


def dense_assign(centres: torch.Tensor, gt_boxes: torch.Tensor, radius: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Centre sampling: cell centres (N, 2) px, boxes (k, 4) xyxy px, radius [px] ->
    (positive (N,) bool, owner (N,) int64 box index; the smallest box wins a shared cell)."""
    gc = (gt_boxes[:, :2] + gt_boxes[:, 2:]) / 2
    near = ((centres[:, None, :] - gc[None, :, :]).abs() <= radius).all(-1)  # (N, k)
    area = ((gt_boxes[:, 2] - gt_boxes[:, 0]) * (gt_boxes[:, 3] - gt_boxes[:, 1]))[None, :].expand_as(near)
    owner = torch.where(near, area, torch.full_like(area, float("inf"))).argmin(1)
    return near.any(1), owner


# -- loss ----------------------------------------------------------------------------------------


class VitlrLoss(torch.nn.Module):
    """The training loss. ``forward(outputs, targets, image_size)``.

    Args (of forward):
        outputs: ``(boxes (B, m, 4), logits (B, m, l + 1))`` or a list of those, one per decoder
            layer (last = final prediction).
        targets: B dicts with ``boxes`` (k, 4) xyxy pixels, ``labels`` (k,) int64 in [0, l),
            ``ignore`` (j, 4) xyxy pixels.
        image_size: (W, H) of the network input [px].
    Returns:
        (total loss, dict of float components of the last layer: focal, ciou, l1, num_gt).
    """

    def __init__(self, cfg: LossConfig, num_states: int) -> None:
        super().__init__()
        self.cfg = cfg
        self.num_states = num_states

    def forward(self, outputs, targets, image_size: tuple[int, int]):
        dense = None
        if isinstance(outputs, dict):  # Vitlr.forward_train
            dense = outputs.get("dense")
            outputs = outputs["layers"]
        layers = outputs if isinstance(outputs, list) else [outputs]
        if not self.cfg.aux_loss:
            layers = layers[-1:]
        w, h = image_size
        scale = torch.tensor([w, h, w, h], dtype=torch.float32)
        num_gt = max(1, sum(int(t["labels"].numel()) for t in targets))
        total = torch.zeros(())
        parts = {}
        for boxes, logits in layers:
            focal, ciou_l, l1 = self._layer(boxes, logits, targets, scale)
            layer_loss = (
                self.cfg.cls_weight * focal + self.cfg.ciou_weight * ciou_l + self.cfg.l1_weight * l1
            ) / num_gt
            total = total + layer_loss
            parts = {
                "focal": float(focal.detach()) / num_gt,
                "ciou": float(ciou_l.detach()) / num_gt,
                "l1": float(l1.detach()) / num_gt,
            }
        if dense is not None and self.cfg.dense_weight > 0:
            d_loss = self._dense(*dense, targets, scale)
            total = total + self.cfg.dense_weight * d_loss
            parts["dense"] = float(d_loss.detach())
        parts["num_gt"] = num_gt
        return total, parts

    def _dense(self, boxes: torch.Tensor, logits: torch.Tensor, targets, scale: torch.Tensor) -> torch.Tensor:
        """Auxiliary dense loss (FCOS/YOLOX-style centre sampling) on the stride-8 cells.

        boxes (B, h*w, 4) normalised cxcywh, logits (B, h*w, l). A cell whose centre is within
        ``dense_radius`` cells of a light's centre is a positive of that light (the smallest one
        when several claim it); cells inside ignore regions get no classification loss.
        """
        b, n, _ = boxes.shape
        w_px, h_px = float(scale[0]), float(scale[1])
        gh, gw = round(h_px / FEATURE_STRIDE), round(w_px / FEATURE_STRIDE)
        ys, xs = torch.meshgrid(
            torch.arange(gh, dtype=torch.float32), torch.arange(gw, dtype=torch.float32), indexing="ij"
        )
        centres = (torch.stack([xs.reshape(-1), ys.reshape(-1)], 1) + 0.5) * FEATURE_STRIDE  # (h*w, 2) px
        r = self.cfg.dense_radius * FEATURE_STRIDE
        cls_target = torch.zeros_like(logits)
        weight = torch.ones(b, n, 1, dtype=logits.dtype)
        pred, gt_px, gt_norm = [], [], []
        for i, t in enumerate(targets):
            g = t["boxes"].float()
            if g.numel():
                pos, owner = dense_assign(centres, g, r)
                idx = torch.nonzero(pos).squeeze(1)
                cls_target[i, idx, t["labels"][owner[idx]]] = 1.0
                pred.append(boxes[i, idx])
                gt_px.append(g[owner[idx]])
                gt_norm.append(xyxy_to_cxcywh(g[owner[idx]]) / scale)
            else:
                pos = torch.zeros(n, dtype=torch.bool)
            ign = t.get("ignore")
            if ign is not None and ign.numel():
                ig = ign.float()
                inside = (
                    (centres[:, None, 0] >= ig[None, :, 0] - r / 2)
                    & (centres[:, None, 0] <= ig[None, :, 2] + r / 2)
                    & (centres[:, None, 1] >= ig[None, :, 1] - r / 2)
                    & (centres[:, None, 1] <= ig[None, :, 3] + r / 2)
                ).any(1)
                weight[i, inside & ~pos] = 0.0
        num_pos = max(1, sum(len(p) for p in pred))
        focal = (sigmoid_focal_loss(logits, cls_target, self.cfg.focal_alpha, self.cfg.focal_gamma) * weight).sum()
        loss = self.cfg.cls_weight * focal
        if pred and num_pos:
            p = torch.cat(pred)
            if len(p):
                loss = loss + self.cfg.ciou_weight * (1 - ciou(cxcywh_to_xyxy(p * scale), torch.cat(gt_px))).sum()
                loss = loss + self.cfg.l1_weight * (p - torch.cat(gt_norm)).abs().sum()
        return loss / num_pos

    def _layer(self, boxes: torch.Tensor, logits: torch.Tensor, targets, scale: torch.Tensor):
        b, m, _ = boxes.shape
        cls_target = torch.zeros_like(logits)
        cls_target[..., self.num_states] = 1.0  # no object unless matched
        weight = torch.ones(b, m, 1, dtype=logits.dtype)
        matched_pred, matched_gt_px, matched_gt_norm = [], [], []
        for i, t in enumerate(targets):
            gt_px = t["boxes"].float()
            gt_norm = xyxy_to_cxcywh(gt_px) / scale
            q, g = hungarian_match(boxes[i].detach(), logits[i].detach(), gt_norm, t["labels"], self.cfg)
            q_t, g_t = torch.from_numpy(q), torch.from_numpy(g)
            if len(q):
                cls_target[i, q_t] = 0.0
                cls_target[i, q_t, t["labels"][g_t]] = 1.0
                matched_pred.append(boxes[i, q_t])
                matched_gt_px.append(gt_px[g_t])
                matched_gt_norm.append(gt_norm[g_t])
            ign = t.get("ignore")
            if ign is not None and ign.numel():
                with torch.no_grad():
                    iof = pairwise_iof(cxcywh_to_xyxy(boxes[i].detach() * scale), ign.float()).max(dim=1).values
                    skip = iof >= self.cfg.ignore_iof
                    skip[q_t] = False
                weight[i, skip] = 0.0
        focal = (sigmoid_focal_loss(logits, cls_target, self.cfg.focal_alpha, self.cfg.focal_gamma) * weight).sum()
        if matched_pred:
            pred = torch.cat(matched_pred)
            ciou_l = (1 - ciou(cxcywh_to_xyxy(pred * scale), torch.cat(matched_gt_px))).sum()
            l1 = (pred - torch.cat(matched_gt_norm)).abs().sum()
        else:
            ciou_l = boxes.sum() * 0.0
            l1 = boxes.sum() * 0.0
        return focal, ciou_l, l1
