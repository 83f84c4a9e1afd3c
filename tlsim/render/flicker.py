"""PWM LED flicker: how much of a camera frame's exposure a pulsed LED lamp is lit.

Units: exposure times [s], PWM frequency [Hz], duty cycle and phase as fractions of one period.

A PWM-driven LED at ``f`` Hz with duty cycle ``D`` is on during ``[k/f, (k + D)/f)``. An exposure
``[t0, t0 + t_e]`` integrates the on-time inside it. With the cumulative on-time in periods
``F(x) = floor(x) D + min(x - floor(x), D)`` and ``x0 = t0 f``, the on-fraction of the frame is::

    on_fraction = (F(x0 + t_e f) - F(x0)) / (t_e f)        (its mean over phase is D)

The frame misses every on interval exactly when the window lies inside one off interval, i.e.
``x0 mod 1`` in ``[D, 1 - t_e f]``. For a uniformly random phase the dark-frame rate is therefore::

    P(dark) = max(0, 1 - D - t_e f)

so with ``t_e >= 1/f`` (or ``t_e >= (1 - D)/f``) the lamp always images lit.
"""

from __future__ import annotations

import numpy as np

from tlsim.errors import ConfigError


def _check_led(exposure_s: float, pwm_hz: float, duty: float) -> None:
    if not (np.all(np.asarray(exposure_s) > 0) and pwm_hz > 0 and 0 < duty <= 1):
        raise ConfigError(
            f"LED flicker needs exposure_s > 0, pwm_hz > 0, 0 < duty <= 1 (got {exposure_s}, {pwm_hz}, {duty})",
            "pass an exposure time [s], a PWM frequency [Hz] and a duty cycle in (0, 1]",
        )


def _on_periods(x: np.ndarray, duty: float) -> np.ndarray:
    """Cumulative on-time from 0 to ``x`` periods, in periods."""
    whole = np.floor(x)
    return whole * duty + np.minimum(x - whole, duty)


def led_on_fraction(exposure_s, phase, pwm_hz: float = 90.0, duty: float = 0.5) -> np.ndarray:
    """Exact fraction of the exposure window during which the LED is on, in [0, 1].

    Args:
        exposure_s: exposure time(s) [s].
        phase: window start as a fraction of the PWM period after an on-edge (any real; mod 1).
        pwm_hz: PWM frequency [Hz].
        duty: on fraction of each period.

    A renderer whose lamp radiance is the time-averaged (perceived) one should draw the lamp at
    ``radiance * on_fraction / duty`` in that frame.
    """
    _check_led(exposure_s, pwm_hz, duty)
    x0 = np.asarray(phase, dtype=np.float64)
    width = np.asarray(exposure_s, dtype=np.float64) * pwm_hz
    return (_on_periods(x0 + width, duty) - _on_periods(x0, duty)) / width


def led_lit_in_frame(exposure_s, phase, pwm_hz: float = 90.0, duty: float = 0.5) -> np.ndarray:
    """Whether the exposure window overlaps any on interval (bool, same shape as ``phase``)."""
    return led_on_fraction(exposure_s, phase, pwm_hz, duty) > 0.0


def led_dark_frame_probability(exposure_s, pwm_hz: float = 90.0, duty: float = 0.5):
    """Chance that a lit LED images dark, for a uniformly random phase:
    ``max(0, 1 - duty - exposure_s * pwm_hz)``."""
    _check_led(exposure_s, pwm_hz, duty)
    return np.maximum(0.0, 1.0 - duty - np.asarray(exposure_s, dtype=np.float64) * pwm_hz)


def led_visible_fraction(exposure_s, pwm_hz: float = 90.0, duty: float = 0.5):
    """Fraction of frames in which a lit LED images lit: ``1 - led_dark_frame_probability``."""
    return 1.0 - led_dark_frame_probability(exposure_s, pwm_hz, duty)
