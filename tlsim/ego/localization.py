"""Localization error: the estimated pose is the true pose plus a slowly drifting bias and white noise.

Each error channel (longitudinal and lateral position in the vehicle frame [m], yaw and
pitch [rad]) is ``bias + white``: the bias is an Ornstein-Uhlenbeck process with stationary
std ``bias_*`` and correlation time ``bias_tau_s``; the white noise has std ``*_std``. All of it
comes from the seeded generator passed in. A fixed ``offset_*`` is added on top (a calibration error).
"""

from __future__ import annotations

import math

import numpy as np

from tlsim.render.camera import Pose
from tlsim.scenes.schema import LocalizationNoise


class Localizer:
    """Turns true poses into estimated ones.

    Args:
        noise: the error model.
        rng: the only source of randomness.
    """

    def __init__(self, noise: LocalizationNoise, rng: np.random.Generator) -> None:
        self.noise = noise
        self.rng = rng
        self._bias_std = np.array([noise.bias_long_m, noise.bias_lat_m, noise.bias_yaw_rad, noise.bias_pitch_rad])
        self._white_std = np.array([noise.long_std_m, noise.lat_std_m, noise.yaw_std_rad, noise.pitch_std_rad])
        self.bias = self._bias_std * rng.standard_normal(4)
        self.offset = np.array([noise.offset_long_m, noise.offset_lat_m, noise.offset_yaw_rad, 0.0])
        self.last_error = np.zeros(4)

    def estimate(self, true: Pose, dt_s: float) -> Pose:
        """The estimated pose ``dt_s`` seconds after the previous estimate."""
        a = math.exp(-max(dt_s, 0.0) / max(self.noise.bias_tau_s, 1e-6))
        self.bias = self.bias * a + self._bias_std * math.sqrt(max(1.0 - a * a, 0.0)) * self.rng.standard_normal(4)
        err = self.bias + self._white_std * self.rng.standard_normal(4) + self.offset
        self.last_error = err
        c, s = math.cos(true.yaw_rad), math.sin(true.yaw_rad)
        dx = err[0] * c - err[1] * s
        dy = err[0] * s + err[1] * c
        return Pose(
            true.x_m + dx, true.y_m + dy, true.z_m, true.yaw_rad + err[2], true.pitch_rad + err[3], true.roll_rad
        )

    @property
    def sigma(self) -> np.ndarray:
        """Total std of each channel (bias and white together): long, lat [m], yaw, pitch [rad]."""
        return np.sqrt(self._bias_std**2 + self._white_std**2)
