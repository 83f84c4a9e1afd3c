"""Episode seeds: any non-negative integer, mapped onto the ranges the seeded parts accept.

Gymnasium accepts every non-negative integer as a seed (stable-baselines3 draws them from
[0, 2**32)); SUMO's ``--seed`` is a C ``int`` and rejects values >= 2**31. :func:`sumo_seed`
folds a seed into SUMO's range: seeds below 2**31 are passed as they are, so every seed recorded
before (suite cases, bench sweeps, notes) keeps its episode, and larger seeds go through numpy's
``SeedSequence``, which mixes every bit of an arbitrarily large integer. The other seeded parts
(rendering, sensor noise, localization, ego routes) take numpy generators, which already accept any
non-negative integer through ``SeedSequence``.
"""

from __future__ import annotations

import numpy as np

from tlsim.errors import ConfigError

#: SUMO's ``--seed`` must be below this (a signed 32-bit integer).
SUMO_SEED_LIMIT = 2**31


def check_seed(seed, what: str = "seed") -> int:
    """``seed`` as an ``int`` if it is a non-negative integer (numpy integers too), else :class:`ConfigError`."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or int(seed) < 0:
        raise ConfigError(f"{what} {seed!r} is not an integer >= 0", "pass a non-negative integer seed")
    return int(seed)


def sumo_seed(seed: int) -> int:
    """SUMO's ``--seed`` for the episode seed ``seed`` (any non-negative integer), in [0, 2**31).

    Deterministic; the identity below 2**31. Collisions between large seeds are possible (2**31
    values) but never between a large seed and itself.
    """
    seed = check_seed(seed)
    if seed < SUMO_SEED_LIMIT:
        return seed
    word = np.random.SeedSequence(seed).generate_state(1, np.uint32)[0]
    return int(word) % SUMO_SEED_LIMIT
