"""Pole registration: re-align the projected crosses of one pole with its detections.

The threshold circles of :mod:`tlsim.selector.ego_lane` cover the localization error the selector
believes in (three sigma). An error it does not model, such as a 1 m map-alignment offset with a
1 deg camera yaw, moves every cross of a pole by more than the spacing of its heads and, close
to the line, by more than the largest circle: the through head's circle then holds only the
neighbouring arrow's detection, and the arrow's state becomes the ego's.

Heads on one pole (or one mast arm) are rigid: a pose error moves their crosses together, by
nearly the same pixels, so the pattern of the crosses survives the error. Registration looks
for the image shift that puts the most crosses of a pole on detections at once, each within half
the crosses' spacing and with a box as tall as the projected housing (within
:data:`SIZE_RATIO`: two poles at 40 and 60 m have nearly the same pattern in the image, but not
the same size), searching shifts up to ``search_radii`` circle radii. Only a shift that
explains at least two heads is taken: one detection alone could be either head, and shifting to
it would only restate the guess that :meth:`EgoLaneSelector._match` refuses to make.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

#: How far a pole's crosses may be moved, in units of their circle's radius.
SEARCH_RADII = 1.5
#: A detection pairs with a cross only if its box height is within this factor of the projected
#: housing height (boxes matched the projection within about 10 % on the T-junction's approach).
SIZE_RATIO = 1.3
#: Below this spacing between a pole's crosses [px], heads cannot be told apart: no registration.
MIN_SPACING_PX = 3.0


def pole_shifts(
    centers: np.ndarray,
    heights: np.ndarray,
    uv: np.ndarray,
    radius: np.ndarray,
    sizes: np.ndarray,
    poles: Sequence,
    search_radii: float = SEARCH_RADII,
) -> tuple[np.ndarray, np.ndarray]:
    """The image shift [px] for each cross (its pole's registration, or ``(0, 0)``), and the
    detection each registered cross was paired with.

    Args:
        centers: (D, 2) detection box centres [px].
        heights: (D,) detection box heights [px].
        uv: (H, 2) projected crosses [px].
        radius: (H,) circle radii [px].
        sizes: (H,) projected housing heights [px].
        poles: (H,) a hashable pole key per cross (``None``: a head on no known pole).
        search_radii: the largest shift, in circle radii of the cross it is taken from.

    Returns:
        ``(shifts, paired)``: (H, 2) shifts to add to ``uv``, and (H,) the index of the detection
        the registration paired with each cross (``-1``: none).
    """
    shifts = np.zeros_like(uv, dtype=float)
    paired = np.full(len(uv), -1, dtype=int)
    if len(centers) < 2:
        return shifts, paired
    groups: dict = {}
    for j, key in enumerate(poles):
        if key is not None:
            groups.setdefault(key, []).append(j)
    for members in groups.values():
        if len(members) < 2:
            continue
        ok = _same_size(heights, sizes[members])
        found = _register(centers, ok, uv[members], radius[members], search_radii)
        if found is not None:
            shifts[members] = found[0]
            for k, i in found[1]:
                paired[members[k]] = i
    return shifts, paired


def _same_size(heights: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """(H, D): whether detection ``i``'s box is as tall as cross ``k``'s housing (within the ratio)."""
    ratio = heights[None, :] / np.maximum(sizes[:, None], 1e-6)
    return (ratio <= SIZE_RATIO) & (ratio >= 1.0 / SIZE_RATIO)


def _register(centers: np.ndarray, ok: np.ndarray, uv: np.ndarray, radius: np.ndarray, search_radii: float):
    """The shift that puts the most of these crosses (one pole) on detections, and its
    (cross, detection) pairs; ``None`` when no shift explains two heads."""
    gaps = np.hypot(*(uv[:, None, :] - uv[None, :, :]).transpose(2, 0, 1))
    spacing = float(gaps[~np.eye(len(uv), dtype=bool)].min())
    if spacing < MIN_SPACING_PX:
        return None
    tol = 0.5 * spacing
    best_key, best = None, None
    for j in range(len(uv)):
        for i, c in enumerate(centers):
            t = c - uv[j]
            if not ok[j, i] or math.hypot(*t) > search_radii * radius[j]:
                continue
            pairs = _pairs(centers, ok, uv + t, tol)
            if len(pairs) < 2:
                continue
            refined = np.mean([centers[i] - uv[k] for k, i in pairs], axis=0)
            key = (-len(pairs), math.hypot(*refined) / float(radius[j]))
            if best_key is None or key < best_key:
                best_key, best = key, (refined, pairs)
    return best


def _pairs(centers: np.ndarray, ok: np.ndarray, crosses: np.ndarray, tol: float) -> list[tuple[int, int]]:
    """Cross-detection pairs closer than ``tol`` [px] and of the same size, each used once, nearest first."""
    d = np.hypot(*(crosses[:, None, :] - centers[None, :, :]).transpose(2, 0, 1))
    d = np.where(ok, d, np.inf)
    pairs, used_k, used_i = [], set(), set()
    for flat in np.argsort(d, axis=None):
        k, i = divmod(int(flat), d.shape[1])
        if d[k, i] >= tol:
            break
        if k not in used_k and i not in used_i:
            pairs.append((k, i))
            used_k.add(k)
            used_i.add(i)
    return pairs
