"""Which lamps of a head are lit, and how lit lamps image under LED flicker.

A head shows its link's state with three lamps (red, yellow, green; red-yellow lights two).
SUMO's ``o`` (blinking) lights the yellow lamp on a 1 Hz, 50 % cycle; ``O`` is dark.
"""

from __future__ import annotations

import math

import numpy as np

from tlsim.render.flicker import led_on_fraction
from tlsim.signals import SignalState

#: Linear RGB of the lit red, yellow and green lamps (LED green is bluish).
LAMP_RGB = np.array([[1.0, 0.07, 0.03], [1.0, 0.52, 0.02], [0.05, 1.0, 0.58]], dtype=np.float32)
#: Linear RGB of the unlit lenses (tinted glass in shade).
LENS_RGB = np.array([[0.030, 0.006, 0.005], [0.030, 0.020, 0.004], [0.005, 0.022, 0.016]], dtype=np.float32)
BLINK_HZ = 1.0
#: ``(red, yellow, green)`` lit for each steady state; the one table both the renderer and the
#: ground truth (which lamps decide a label) read, so they cannot disagree.
STATE_LAMPS = {
    SignalState.RED: (True, False, False),
    SignalState.RED_YELLOW: (True, True, False),
    SignalState.YELLOW: (False, True, False),
    SignalState.GREEN: (False, False, True),
    SignalState.OFF: (False, False, False),
    SignalState.UNKNOWN: (False, False, False),
}


def lit_lamps(sumo_char: str, t_s: float) -> tuple[bool, bool, bool]:
    """``(red, yellow, green)`` lit for one SUMO link-state character at time ``t_s`` [s]."""
    if sumo_char == "o":
        return (False, (t_s * BLINK_HZ) % 1.0 < 0.5, False)
    return STATE_LAMPS[SignalState.from_sumo(sumo_char)]


def flicker_fraction(exposure_s: float, t_s: float, phase: float, pwm_hz: float, duty: float) -> float:
    """Mean emission over the exposure relative to a DC lamp (1.0 = as bright as unflickered).

    The PWM phase at the exposure start is ``phase + t_s * pwm_hz`` (cycles); the on-fraction
    of the window is divided by the duty, so the time-average brightness equals a DC lamp's.
    """
    start = (phase + t_s * pwm_hz) % 1.0
    frac = float(led_on_fraction(exposure_s, start, pwm_hz, duty))
    return frac / duty


def arrow_polygon(kind: str, radius_m: float) -> np.ndarray:
    """A turn arrow in the lamp plane, ``(N, 2)`` in (side [m], up [m]); side > 0 is the viewer's left."""
    r = radius_m
    pts = np.array(
        [[-0.75, 0.12], [0.05, 0.12], [0.05, 0.42], [0.75, 0.0], [0.05, -0.42], [0.05, -0.12], [-0.75, -0.12]]
    )
    if kind == "left":
        pts[:, 0] *= 1.0
    else:
        pts[:, 0] *= -1.0
    return pts * r


def lamp_outline(center: np.ndarray, normal: np.ndarray, radius_m: float, arrow: str, sides: int = 14) -> np.ndarray:
    """3D outline ``(N, 3)`` of the lit area of a lamp: a disc, or an arrow for arrow heads.

    ``normal`` is the direction the lamp faces; "left" is the left of a driver facing the lamp.
    """
    # Seen by the driver facing the head, the driver's left is the head's right-hand side.
    side = np.array([normal[1], -normal[0], 0.0])  # driver's left, seen from the front
    side /= max(np.linalg.norm(side), 1e-9)
    up = np.array([0.0, 0.0, 1.0])
    if arrow in ("left", "right"):
        flat = arrow_polygon(arrow, radius_m * 0.95)
        # arrow_polygon points +x towards the arrow tip; a left arrow's tip is at the driver's left
        return center + flat[:, 0:1] * side + flat[:, 1:2] * up
    ang = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    return center + radius_m * (np.cos(ang)[:, None] * side + np.sin(ang)[:, None] * up)
