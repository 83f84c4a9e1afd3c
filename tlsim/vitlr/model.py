"""ViTLR: the video traffic-light recognition network (Fan et al., "Video-based Traffic Light
Recognition by Rockchip RV1126 for Autonomous Driving").

Structure
---------
The network reads the current frame and the ``n - 1`` frames before it and predicts, for the
current frame, ``m`` boxes with a distribution over ``l`` states plus "no object"::

    frames (B, n, 3, H, W) in [0, 1] RGB, oldest first, the last one is the current frame t
      |  backbone, applied to every frame on its own (a runtime caches its output per frame)
      v
    features n x (B, 2D_f, H/8, W/8)          YOLOX CSPDarknet + PAFPN, levels fused at stride 8,
      |                                       then the YOLOX-style regression and classification
      |                                       branches: F_k = {R_k, C_k} (paper eq. 4)
      |  temporal_head
      v
    Concat over frames -> convolutional projection (CvT: depthwise s x s -> BN -> pointwise)
      -> CNN encoder: ConvNeXt blocks (7x7 depthwise, LayerNorm, 1x1, ReLU, 1x1)
      -> CNN decoder (DECO): query grid (qh, qw), m = qh * qw queries; per layer
           SIM: depthwise conv over the query map + FFN
           CIM: nearest-upsample queries to the feature size, add the encoder map, depthwise
                conv, MaxPool with a fixed kernel (= query stride) back to the query grid, FFN
      -> heads (1x1 convs = per-query FFN): box (cx, cy, w, h) normalised to the input size,
         logits (l + 1), the last one is "no object"

Boxes are predicted relative to each query's cell: ``cx = ref_x + (2 sigmoid(a) - 1) * range``
and ``w = max_box * sigmoid(b) ** 2`` (pixels, then divided by the input size). This keeps the
whole network translation-equivariant with period ``8 * query_stride`` pixels, so it can train
on aligned crops and run on the full frame with the same weights, and it makes a query answer for
the lights near its own cell, which is what lets a DETR-style set predictor converge within a CPU
budget. The decoder's initial queries are the encoder map max-pooled to the query grid plus one
learned embedding shared by all cells (DECO learns a free embedding per query; that would tie a
query to an absolute image position and forbid crop training). A learned embedding of the
position inside the query cell, tiled over the encoder map, gives the pooled queries back the
sub-cell position that max pooling discards. A small training-only head on the encoder map
serves the auxiliary dense loss (:mod:`tlsim.vitlr.losses`); it is neither run at
inference nor exported.

Ops and shapes (RKNN)
---------------------
Only Conv (incl. depthwise), BatchNorm (folded into Conv on export), LayerNorm (exported as
Transpose -> LayerNormalization -> Transpose, because the NPU's LayerNorm works on the last axis),
ReLU, SiLU (exported as Sigmoid * Mul), nearest Resize with integer scales, MaxPool with fixed
kernels, Concat, Add and Mul. No adaptive pooling, no dynamic shapes, no reshape: the exported
head returns maps ``(B, 4, qh, qw)`` and ``(B, l + 1, qh, qw)``; :mod:`tlsim.vitlr.postprocess`
flattens them. YOLOX's Focus stem (strided slicing) is replaced by a 3x3 stride-2 conv.

Resolution
----------
The default input is the renderer's full frame, 640 x 384 (W x H), no resizing: in our data
half of the lights are under 5 px wide (a quarter under 3 px, at 100-150 m), so every
down-scaling loses far lights. The decoder reads the stride-8 map (80 x 48), where a 3 px light
still covers part of a cell; the query stride of 2 cells gives a 40 x 24 grid, m = 960 queries,
one per 16 x 16 px, so heads side by side on one mast get separate queries and a query has
little ground to cover when it places a 3 px box (query stride 4, 240 queries of 32 px, learned
~40x slower in a 700-step trial). Training uses crops of half the frame (320 x 192) by
default; evaluation and deployment run on the full frame with the same weights (see
:class:`tlsim.vitlr.train_config.TrainConfig`).

Modules
-------
:mod:`tlsim.vitlr.config` (:class:`VitlrConfig`), :mod:`tlsim.vitlr.backbone`,
:mod:`tlsim.vitlr.temporal_head`; this one assembles them (:class:`Vitlr`) and reads and writes
model folders (``weights.pt`` + ``config.json``).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import torch
from torch import nn
from torch.utils.flop_counter import FlopCounterMode

from tlsim.config import from_dict, to_dict
from tlsim.errors import ConfigError
from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.vitlr.backbone import Backbone
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.temporal_head import TemporalHead


class Vitlr(nn.Module):
    """The whole network: :class:`Backbone` per frame + :class:`TemporalHead`.

    ``forward(frames)``: frames (B, n, 3, H, W) float RGB in [0, 1], oldest first ->
    ``(boxes (B, m, 4), logits (B, m, l + 1))`` for the last frame (see :class:`TemporalHead`).

    ``past_grad=False`` (training only) runs the backbone on the n - 1 past frames without
    gradients: it shares its weights with the current frame's pass, which gets the gradient,
    and it saves most of the backward cost of multi-frame training on a CPU.
    """

    def __init__(self, cfg: VitlrConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.backbone = Backbone(cfg)
        self.temporal_head = TemporalHead(cfg)

    def features(self, frames: torch.Tensor, past_grad: bool = True) -> torch.Tensor:
        """frames (B, n, 3, H, W) -> features (B, n, 2 D_f, H/8, W/8)."""
        b, n, c, h, w = frames.shape
        if past_grad or n == 1 or not torch.is_grad_enabled():
            f = self.backbone(frames.reshape(b * n, c, h, w))
            return f.reshape(b, n, *f.shape[1:])
        with torch.no_grad():
            past = self.backbone(frames[:, :-1].reshape(b * (n - 1), c, h, w))
        cur = self.backbone(frames[:, -1])
        return torch.cat([past.reshape(b, n - 1, *past.shape[1:]), cur.unsqueeze(1)], dim=1)

    def forward(self, frames: torch.Tensor, all_layers: bool = False, past_grad: bool = True):
        return self.temporal_head(self.features(frames, past_grad=past_grad), all_layers=all_layers)

    def forward_train(self, frames: torch.Tensor, past_grad: bool = True) -> dict:
        """Training outputs for frames (B, n, 3, H, W); see :meth:`TemporalHead.forward_train`."""
        return self.temporal_head.forward_train(self.features(frames, past_grad=past_grad))


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


def count_flops(model: Vitlr, streaming: bool = False) -> float:
    """Forward FLOPs (2 x multiply-accumulates, as YOLOX reports "GFLOPs") at batch 1.

    ``streaming=True`` counts one backbone pass plus the head (the runtime caches the other n - 1
    frames' features); otherwise n backbone passes plus the head.
    """
    cfg = model.cfg
    was_training = model.training
    model.eval()
    try:
        with torch.no_grad():
            x = torch.zeros(1, 3, cfg.input_h, cfg.input_w)
            with FlopCounterMode(display=False) as counter:
                model.backbone(x)
            backbone = counter.get_total_flops()
            feats = [torch.zeros(1, cfg.feature_channels, *cfg.feature_size) for _ in range(cfg.frames)]
            with FlopCounterMode(display=False) as counter:
                model.temporal_head(feats)
            head = counter.get_total_flops()
    finally:
        model.train(was_training)
    return float(backbone * (1 if streaming else cfg.frames) + head)


def build_model(cfg: VitlrConfig) -> Vitlr:
    """A freshly initialised :class:`Vitlr` for ``cfg``."""
    return Vitlr(cfg)


# -- model folders ---------------------------------------------------------------------------------

WEIGHTS_FILE = "weights.pt"
CONFIG_FILE = "config.json"


def save_model_dir(model: Vitlr, folder, extra: dict | None = None) -> None:
    """Write ``folder/weights.pt`` (state_dict only) and ``folder/config.json``, atomically.

    ``config.json`` holds ``{"model": VitlrConfig fields, **extra}`` (the training policy, the
    training command, validation metrics...).
    """
    folder = Path(folder)
    buf = io.BytesIO()
    torch.save({k: v.detach().clone().contiguous() for k, v in model.state_dict().items()}, buf)
    atomic_write_bytes(folder / WEIGHTS_FILE, buf.getvalue())
    atomic_write_text(folder / CONFIG_FILE, json.dumps({"model": to_dict(model.cfg), **(extra or {})}, indent=1) + "\n")


def load_model_dir(folder) -> tuple[Vitlr, dict]:
    """Load a ``models/<name>/`` folder -> (model in eval mode, the whole config.json dict)."""
    folder = Path(folder)
    cfg_path, w_path = folder / CONFIG_FILE, folder / WEIGHTS_FILE
    if not cfg_path.is_file() or not w_path.is_file():
        raise ConfigError(
            f"model folder {folder} has no {CONFIG_FILE} and {WEIGHTS_FILE}",
            "pass --model pointing at a folder written by tlsim.vitlr.train (e.g. models/vitlr3)",
        )
    try:
        meta = json.loads(cfg_path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as err:
        raise ConfigError(f"{cfg_path}: malformed JSON (line {err.lineno}: {err.msg})", "re-export the model") from None
    if not isinstance(meta, dict) or "model" not in meta:
        raise ConfigError(f"{cfg_path}: no 'model' section", "re-export the model with tlsim.vitlr.train")
    cfg = from_dict(VitlrConfig, meta["model"], source=str(cfg_path), path="model")
    model = build_model(cfg)
    try:
        state = torch.load(w_path, map_location="cpu", weights_only=True)
    except Exception as err:  # a truncated file, or a pickle that is more than tensors
        raise ConfigError(
            f"{w_path}: cannot load weights ({type(err).__name__}: {str(err).splitlines()[0][:120]})",
            "re-export the model; weights.pt must be a state_dict written by tlsim.vitlr.train",
        ) from None
    try:
        model.load_state_dict(state)
    except (RuntimeError, TypeError, AttributeError):
        mine = set(model.state_dict())
        theirs = set(state) if isinstance(state, dict) else set()
        missing, extra = sorted(mine - theirs), sorted(theirs - mine)
        detail = (
            f"missing {missing[0]!r} and {len(missing) - 1} more"
            if missing
            else f"unexpected {extra[0]!r}"
            if extra
            else "tensor shapes differ"
        )
        raise ConfigError(
            f"{w_path}: weights do not fit {cfg_path.name} ({detail})",
            "weights and config.json must come from the same run (and code version); re-export",
        ) from None
    model.eval()
    return model, meta
