"""Intelligent Driver Model longitudinal control (Treiber et al., 2000).

Used by the stage-1 ``tlsim.run`` ego driver and by reference agents: it follows a
leader and treats a stop line it must stop at as a standing obstacle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional


@dataclass(frozen=True)
class IdmParams:
    """IDM parameters.

    Attributes:
        a_max_mps2: maximum acceleration [m/s^2].
        b_comf_mps2: comfortable deceleration [m/s^2].
        t_headway_s: desired time headway [s].
        s0_m: standstill gap [m].
        delta: acceleration exponent.
        a_min_mps2: hardest braking it will command [m/s^2] (negative).
    """

    a_max_mps2: float = 1.5
    b_comf_mps2: float = 2.5
    t_headway_s: float = 1.2
    s0_m: float = 2.0
    delta: float = 4.0
    a_min_mps2: float = -6.0


def idm_accel(
    v_mps: float,
    v_desired_mps: float,
    gap_m: Optional[float] = None,
    v_lead_mps: float = 0.0,
    p: IdmParams = IdmParams(),
) -> float:
    """IDM acceleration [m/s^2] at speed ``v_mps``, with an obstacle ``gap_m`` ahead moving at ``v_lead_mps``."""
    v_des = max(v_desired_mps, 0.1)
    acc = p.a_max_mps2 * (1.0 - (max(v_mps, 0.0) / v_des) ** p.delta)
    if gap_m is not None:
        dv = v_mps - v_lead_mps
        s_star = p.s0_m + max(0.0, v_mps * p.t_headway_s + v_mps * dv / (2.0 * math.sqrt(p.a_max_mps2 * p.b_comf_mps2)))
        acc -= p.a_max_mps2 * (s_star / max(gap_m, 0.1)) ** 2
    return max(p.a_min_mps2, min(p.a_max_mps2, acc))


def can_stop(distance_m: float, v_mps: float, reaction_s: float = 1.0, decel_mps2: float = 3.0) -> bool:
    """True when a stop before ``distance_m`` is possible: d > v*t_r + v^2/(2b) (the amber rule)."""
    return distance_m > v_mps * reaction_s + v_mps**2 / (2.0 * decel_mps2)
