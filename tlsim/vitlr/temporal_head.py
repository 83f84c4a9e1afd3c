"""The ViTLR temporal head: the cached features of n frames in, ``m`` boxes and state logits out.

Projection -> ConvNeXt encoder -> DECO decoder over a query grid -> per-query box and state
heads (layers in :mod:`tlsim.vitlr.head_layers`). Boxes are predicted relative to each query's
cell (see :mod:`tlsim.vitlr.model`). A training-only dense head on the encoder map serves the
auxiliary dense loss of :mod:`tlsim.vitlr.losses`.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from tlsim.vitlr.config import FEATURE_STRIDE, VitlrConfig
from tlsim.vitlr.head_layers import ConvNeXtBlock, ConvProjection, DecoderLayer


class TemporalHead(nn.Module):
    """Projection + encoder + decoder + heads over the cached features of n frames.

    ``forward(features)``: a list/tuple of n tensors (B, 2 D_f, h, w), oldest first, or one
    stacked tensor (B, n, 2 D_f, h, w) -> ``(boxes (B, m, 4), logits (B, m, l + 1))``, boxes
    normalised (cx, cy, w, h) in [0, 1] of the input size, queries in row-major grid order.
    ``forward_maps`` returns the same as maps (B, 4, qh, qw), (B, l + 1, qh, qw) (export path);
    with ``all_layers=True`` both return a list with one output per decoder layer (for the
    auxiliary losses), the last one being the prediction.
    """

    def __init__(self, cfg: VitlrConfig) -> None:
        super().__init__()
        self.cfg = cfg
        d = cfg.head_dim
        self.proj = ConvProjection(cfg.frames * cfg.feature_channels, d, cfg.proj_kernel)
        self.encoder = nn.Sequential(*[ConvNeXtBlock(d, cfg.ffn_ratio) for _ in range(cfg.enc_layers)])
        self.query_pool = nn.MaxPool2d(cfg.query_stride, cfg.query_stride)
        self.query_in = nn.Conv2d(d, d, 1)
        self.query_embed = nn.Parameter(torch.zeros(1, d, 1, 1))
        # Where a feature cell sits inside its query cell: a learned k x k embedding tiled over the
        # map (periodic, so equivariance with the query-cell period is kept). Max pooling throws
        # position away; this tells a pooled query where inside its cell the light sits.
        self.cell_pos = nn.Parameter(torch.randn(1, d, cfg.query_stride, cfg.query_stride) * 0.1)
        self.decoder = nn.ModuleList(
            [
                DecoderLayer(d, cfg.ffn_ratio, cfg.sim_kernel, cfg.cim_kernel, cfg.query_stride)
                for _ in range(cfg.dec_layers)
            ]
        )
        self.cls_head = nn.Conv2d(d, cfg.num_states + 1, 1)
        self.box_head = nn.Sequential(nn.Conv2d(d, d, 1), nn.ReLU(), nn.Conv2d(d, d, 1), nn.ReLU(), nn.Conv2d(d, 4, 1))
        # Training-only dense head on the encoder map (stride 8): the auxiliary dense loss of
        # tlsim.vitlr.losses supervises every cell near a light, which trains backbone and
        # encoder for 3 px lights long before the one-to-one decoder has settled. Not exported.
        self.dense_cls = nn.Conv2d(d, cfg.num_states, 1)
        self.dense_box = nn.Sequential(nn.Conv2d(d, d, 1), nn.ReLU(), nn.Conv2d(d, 4, 1))
        a, b, c = self._box_affine(*cfg.query_grid)
        # Not saved in the state_dict: they follow from the config.
        self.register_buffer("box_a", a, persistent=False)
        self.register_buffer("box_b", b, persistent=False)
        self.register_buffer("box_c", c, persistent=False)
        self._init_heads()

    def _init_heads(self) -> None:
        prior = 0.01  # focal-loss prior (Lin et al.): every state starts unlikely, no-object likely
        bias = -math.log((1 - prior) / prior)
        nn.init.constant_(self.cls_head.bias, bias)
        nn.init.constant_(self.dense_cls.bias, bias)
        with torch.no_grad():
            self.cls_head.bias[-1] = -bias
        # Start at the cell centre with a 5 x 13 px box, a typical far vertical head.
        s = self.cfg.box_max_px
        for last in (self.box_head[-1], self.dense_box[-1]):
            nn.init.zeros_(last.weight)
            with torch.no_grad():
                last.bias.copy_(torch.tensor([0.0, 0.0, _logit(math.sqrt(5.0 / s)), _logit(math.sqrt(13.0 / s))]))

    def _stack(self, features) -> torch.Tensor:
        if isinstance(features, torch.Tensor):
            if features.dim() != 5:
                raise ValueError(f"stacked features must be (B, n, C, h, w), got {tuple(features.shape)}")
            b, n, c, h, w = features.shape
            x = features.reshape(b, n * c, h, w)
        else:
            n = len(features)
            x = torch.cat(list(features), dim=1)
        if n != self.cfg.frames:
            raise ValueError(f"the head was built for {self.cfg.frames} frames, got {n}")
        return x

    def _box_affine(
        self, qh: int, qw: int, cell: float | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Constant maps (1, 4, qh, qw) A, B, C with ``box = s * (s * A + B) + C``, s = sigmoid(raw).

        cx = ref_x + (2 s - 1) range_x and w = max_box * s^2 (normalised), written as one
        elementwise polynomial so the export needs no slicing: only Mul and Add with constants.
        ``cell`` is the grid's cell size [px] (default: the query cell).
        """
        cfg = self.cfg
        cell = float(cfg.query_cell_px if cell is None else cell)
        in_h, in_w = qh * cell, qw * cell
        rx, ry = cfg.box_range_cells * cell / in_w, cfg.box_range_cells * cell / in_h
        ref_x = ((torch.arange(qw, dtype=torch.float32) + 0.5) / qw).view(1, qw).expand(qh, qw)
        ref_y = ((torch.arange(qh, dtype=torch.float32) + 0.5) / qh).view(qh, 1).expand(qh, qw)
        zero = torch.zeros(qh, qw)
        a = torch.stack([zero, zero, zero + cfg.box_max_px / in_w, zero + cfg.box_max_px / in_h]).unsqueeze(0)
        b = torch.stack([zero + 2 * rx, zero + 2 * ry, zero, zero]).unsqueeze(0)
        c = torch.stack([ref_x - rx, ref_y - ry, zero, zero]).unsqueeze(0)
        return a, b, c

    def _decode(self, q: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        logits = self.cls_head(q)
        s = torch.sigmoid(self.box_head(q))
        qh, qw = q.shape[-2:]
        if (qh, qw) == tuple(self.box_a.shape[-2:]):
            a, b, c = self.box_a, self.box_b, self.box_c
        else:  # a training crop: same formula, other grid
            a, b, c = (t.to(q.device, q.dtype) for t in self._box_affine(qh, qw))
        return s * (s * a + b) + c, logits

    def _cell_pos_map(self, h, w) -> torch.Tensor:
        """The cell position embedding tiled to (1, D, h, w)."""
        k = self.cfg.query_stride
        reps = (1, 1, int(h) // k, int(w) // k)
        if torch.onnx.is_in_onnx_export():
            # one constant in the graph (a plain Add), instead of Tile/Expand ops
            return torch.from_numpy(np.tile(self.cell_pos.detach().cpu().numpy(), reps))
        return self.cell_pos.repeat(*reps)

    def _memory(self, features) -> torch.Tensor:
        memory = self.encoder(self.proj(self._stack(features)))
        return memory + self._cell_pos_map(*memory.shape[-2:])

    def _decoder(self, memory: torch.Tensor, all_layers: bool):
        q = self.query_in(self.query_pool(memory)) + self.query_embed
        outs = []
        for i, layer in enumerate(self.decoder):
            q = layer(q, memory)
            if all_layers or i == len(self.decoder) - 1:
                outs.append(self._decode(q))
        return outs if all_layers else outs[-1]

    def forward_maps(self, features, all_layers: bool = False):
        return self._decoder(self._memory(features), all_layers)

    def forward(self, features, all_layers: bool = False):
        outs = self.forward_maps(features, all_layers=all_layers)
        if all_layers:
            return [(_flatten(b), _flatten(l)) for b, l in outs]
        return _flatten(outs[0]), _flatten(outs[1])

    def forward_train(self, features) -> dict:
        """Training outputs: ``{"layers": [(boxes (B, m, 4), logits (B, m, l + 1)) per decoder
        layer], "dense": (boxes (B, h * w, 4), logits (B, h * w, l))}``; the dense pair is the
        auxiliary stride-8 head (boxes normalised cxcywh, row-major cells)."""
        memory = self._memory(features)
        layers = [(_flatten(b), _flatten(l)) for b, l in self._decoder(memory, all_layers=True)]
        h, w = memory.shape[-2:]
        a, b, c = (t.to(memory.device, memory.dtype) for t in self._box_affine(h, w, FEATURE_STRIDE))
        s = torch.sigmoid(self.dense_box(memory))
        return {"layers": layers, "dense": (_flatten(s * (s * a + b) + c), _flatten(self.dense_cls(memory)))}


def _flatten(x: torch.Tensor) -> torch.Tensor:
    """(B, C, qh, qw) -> (B, qh * qw, C), row-major over the grid."""
    return x.flatten(2).transpose(1, 2)


def _logit(p: float) -> float:
    return math.log(p / (1.0 - p))
