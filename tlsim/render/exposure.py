"""Auto-exposure schedule: the exposure time and analog gain of each frame of an episode.

Units: brightness in stops relative to nominal exposure [EV], exposure times [s], gains [dB]
(20 log10 of the amplitude factor), frame times [s]. The image brightness factor of a frame is
``2**ev * 10**(gain_db / 20)`` (:func:`tlsim.render.isp.apply_exposure`). All randomness comes
from the ``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tlsim.errors import ConfigError

EXPOSURE_MODES = ("constant", "random_walk", "ramp")

#: One stop in dB of gain: 20 log10(2).
_DB_PER_STOP = 20.0 * math.log10(2.0)


@dataclass(frozen=True)
class ExposureSample:
    """The exposure of one frame.

    Attributes:
        t_s: frame time [s].
        ev_target: brightness the auto-exposure wants, in stops relative to nominal [EV].
        ev: the part realised by exposure time, ``log2(exposure_s / base_exposure_s)`` [EV].
        gain_db: analog gain [dB]; realises what exposure time could not (night, tunnels).
        exposure_s: exposure time [s].
    """

    t_s: float
    ev_target: float
    ev: float
    gain_db: float
    exposure_s: float


@dataclass(frozen=True)
class ExposureSchedule:
    """How the camera's exposure varies over an episode.

    Modes:
        ``constant``: ``ev_mean`` throughout.
        ``random_walk``: Ornstein-Uhlenbeck around ``ev_mean`` with stationary std ``ev_std``
            [EV] and time constant ``tau_s`` [s] (auto-exposure hunting, clouds).
        ``ramp``: linear from ``ev_start`` to ``ev_end`` over ``ramp_duration_s`` [s] beginning at
            ``ramp_start_s`` [s] (tunnel exit, turning into the sun).

    The target EV is split the way an auto-exposure does: exposure time
    ``base_exposure_s * 2**ev_target`` clipped to ``[min_exposure_s, max_exposure_s]``, and the
    rest, when exposure time is at its maximum, as gain on top of ``gain_db`` (up to
    ``max_gain_db``). The image brightness factor is ``2**ev * 10**(gain_db / 20)``.
    """

    mode: str = "constant"
    ev_mean: float = 0.0
    ev_std: float = 0.5
    tau_s: float = 2.0
    ev_start: float = 0.0
    ev_end: float = 0.0
    ramp_start_s: float = 0.0
    ramp_duration_s: float = 1.0
    base_exposure_s: float = 2e-3
    min_exposure_s: float = 1.0 / 8000.0
    max_exposure_s: float = 1.0 / 30.0
    gain_db: float = 0.0
    max_gain_db: float = 36.0

    def __post_init__(self) -> None:
        if self.mode not in EXPOSURE_MODES:
            raise ConfigError(
                f"exposure mode {self.mode!r} is unknown",
                f"use one of {', '.join(EXPOSURE_MODES)}",
            )
        if self.ev_std < 0 or self.tau_s <= 0 or self.ramp_duration_s <= 0:
            raise ConfigError(
                f"exposure schedule needs ev_std >= 0, tau_s > 0, ramp_duration_s > 0 "
                f"(got {self.ev_std}, {self.tau_s}, {self.ramp_duration_s})",
                "fix those values in the exposure config",
            )
        if not 0 < self.min_exposure_s <= self.base_exposure_s <= self.max_exposure_s:
            raise ConfigError(
                f"exposure times need 0 < min_exposure_s <= base_exposure_s <= max_exposure_s "
                f"(got {self.min_exposure_s}, {self.base_exposure_s}, {self.max_exposure_s})",
                "fix the exposure times [s] in the exposure config",
            )
        if not 0 <= self.gain_db <= self.max_gain_db:
            raise ConfigError(
                f"exposure gains need 0 <= gain_db <= max_gain_db (got {self.gain_db}, {self.max_gain_db})",
                "fix the gains [dB] in the exposure config",
            )

    def ev_at(self, t_s: float) -> float:
        """Deterministic target EV at time ``t_s`` [s] (the mean for ``random_walk``)."""
        if self.mode == "ramp":
            frac = min(max((t_s - self.ramp_start_s) / self.ramp_duration_s, 0.0), 1.0)
            return self.ev_start + frac * (self.ev_end - self.ev_start)
        return self.ev_mean

    def start(self, rng: np.random.Generator, t_s: float = 0.0) -> ExposureSample:
        """First frame; ``random_walk`` draws from its stationary distribution."""
        ev = self.ev_at(t_s)
        if self.mode == "random_walk":
            ev += self.ev_std * float(rng.standard_normal())
        return self._realise(t_s, ev)

    def step(self, prev: ExposureSample, dt_s: float, rng: np.random.Generator) -> ExposureSample:
        """The frame ``dt_s`` [s] after ``prev``.

        ``random_walk`` uses the exact OU transition, so the statistics do not depend on the
        frame rate: ``x' = mu + (x - mu) a + std sqrt(1 - a^2) n``, ``a = exp(-dt / tau)``.
        """
        if dt_s < 0:
            raise ConfigError(f"exposure step dt_s={dt_s} is negative", "step forward in time")
        t_s = prev.t_s + dt_s
        if self.mode != "random_walk":
            return self._realise(t_s, self.ev_at(t_s))
        a = math.exp(-dt_s / self.tau_s)
        noise = self.ev_std * math.sqrt(1.0 - a * a) * float(rng.standard_normal())
        return self._realise(t_s, self.ev_mean + (prev.ev_target - self.ev_mean) * a + noise)

    def _realise(self, t_s: float, ev_target: float) -> ExposureSample:
        exposure_s = min(max(self.base_exposure_s * 2.0**ev_target, self.min_exposure_s), self.max_exposure_s)
        ev = math.log2(exposure_s / self.base_exposure_s)
        gain_db = min(self.gain_db + max(ev_target - ev, 0.0) * _DB_PER_STOP, self.max_gain_db)
        return ExposureSample(t_s, ev_target, ev, gain_db, exposure_s)
