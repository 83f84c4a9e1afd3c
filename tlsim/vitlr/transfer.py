"""Initialising a ViTLR from another one's weights (``--init``), across frame counts.

Tensors of equal shape are copied; the temporal projection, whose input is the n frames'
feature maps stacked oldest first, is mapped frame by frame (:func:`frame_mapping`).
"""

from __future__ import annotations

import torch

from tlsim.errors import ConfigError
from tlsim.vitlr.model import Vitlr


def frame_mapping(src_frames: int, n: int) -> list[tuple[int, tuple[int, ...], float]]:
    """How :func:`init_from` maps a ``src_frames``-frame temporal projection to n frames.

    One entry per new frame, oldest first: ``(k, group, scale)``. The new frame takes source
    frame k's per-channel tensors (depthwise kernel, BatchNorm) and ``scale`` times the sum of
    the pointwise weight blocks of the source frames in ``group`` (empty: zero weights).

    * n a multiple of ``src_frames`` (I3D-style inflation, ViTLR-1 -> ViTLR-5): tiled, scaled by
      ``src_frames / n``; on n identical frames the new model computes what the source did.
    * n > ``src_frames`` otherwise (extension, ViTLR-3 -> ViTLR-5): the source's frames become the
      newest ones; the older frames copy the source's oldest per-channel tensors with zero
      pointwise weights. The new model computes the source's output on its newest frames, for
      any input.
    * n < ``src_frames`` (reduction, ViTLR-3 -> ViTLR-1): the newest n - 1 frames map one to one;
      the oldest new frame sums the pointwise blocks of the remaining source frames and takes
      the newest of those frames' per-channel tensors. Exact only where those tensors agree, so
      it is a starting point for fine-tuning, not the source's output.
    """
    if src_frames < 1 or n < 1:
        raise ConfigError(f"cannot map {src_frames} frames to {n}", "use models with at least one frame")
    if n % src_frames == 0:
        return [(j % src_frames, (j % src_frames,), src_frames / n) for j in range(n)]
    if n > src_frames:
        extra = n - src_frames
        return [(0, (), 1.0)] * extra + [(j, (j,), 1.0) for j in range(src_frames)]
    folded = src_frames - n  # source frames 0..folded go into the oldest new frame
    return [(folded, tuple(range(folded + 1)), 1.0)] + [(folded + j, (folded + j,), 1.0) for j in range(1, n)]


def init_from(model: Vitlr, state: dict, src_frames: int) -> list[str]:
    """Initialise ``model`` from another ViTLR's ``state`` (e.g. ViTLR-3 -> ViTLR-5); returns the
    names of the tensors it could not take.

    Tensors of equal shape are copied. The temporal projection's input is the frames' feature
    maps stacked oldest first (frame-major); its tensors are mapped from ``src_frames`` to the
    model's n frames by :func:`frame_mapping` (exact for inflation and extension, a starting
    point for reduction), so training starts from the source's accuracy and learns the temporal
    mixing from there.
    """
    n = model.cfg.frames
    plan = frame_mapping(src_frames, n)
    mine = model.state_dict()
    new, skipped = {}, []

    def blocks(value: torch.Tensor, dim: int) -> list[torch.Tensor]:
        return list(value.chunk(src_frames, dim))

    for key, value in state.items():
        if key not in mine:
            skipped.append(key)
            continue
        target = mine[key]
        if value.shape == target.shape:
            new[key] = value
        elif key == "temporal_head.proj.pw.weight" and value.shape[1] * n == target.shape[1] * src_frames:
            src = blocks(value, 1)
            new[key] = torch.cat(
                [sum((src[i] for i in group), torch.zeros_like(src[0])) * scale for _, group, scale in plan], 1
            )
        elif (
            key.startswith(("temporal_head.proj.dw.", "temporal_head.proj.bn."))
            and value.dim() >= 1
            and value.shape[0] * n == target.shape[0] * src_frames
        ):
            src = blocks(value, 0)
            new[key] = torch.cat([src[k] for k, _, _ in plan], 0)
        else:
            skipped.append(key)
    model.load_state_dict({**mine, **new})
    return skipped
