"""Sensing conditions realised for one episode: light level, sky, sun, haze, exposure, flicker.

:func:`realise` turns the scene's :class:`~tlsim.scenes.schema.Conditions` and a seed into the
numbers the renderer uses. Everything random is drawn here from the seed, once per episode
(per-frame randomness is the exposure walk and sensor noise, drawn in the renderer).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tlsim.render.exposure import ExposureSchedule
from tlsim.scenes.schema import Conditions

#: Weather -> (light factor, haze visibility [m], sky tint blend to grey).
_WEATHER = {"clear": (1.0, 1500.0, 0.0), "overcast": (0.6, 700.0, 0.7), "rain": (0.45, 300.0, 0.9)}


@dataclass(frozen=True)
class RealisedConditions:
    """Per-episode rendering conditions.

    Attributes:
        illumination: scene light relative to clear noon (1.0) [linear factor].
        night: lamps and vehicle lights dominate (illumination < 0.05).
        sun_dir_world: unit vector towards the sun (ENU).
        sun_elevation_rad: elevation of the sun [rad] (negative below the horizon).
        sky_horizon, sky_zenith: sky radiance (linear RGB) at the horizon and the top of the image.
        haze_m: meteorological visibility [m] for aerial perspective.
        ev_auto: auto-exposure compensation for the light level [EV].
        exposure: the per-frame exposure schedule; its EV includes ``ev_auto``.
        flicker: LED PWM flicker is on.
        pwm_hz, duty: PWM frequency [Hz] and duty cycle of the lamps.
        lamp_radiance: radiance of a lit lamp at nominal exposure [linear, 1 = white paper at noon].
        jpeg_quality: JPEG quality or None.
    """

    illumination: float
    night: bool
    sun_dir_world: np.ndarray
    sun_elevation_rad: float
    sky_horizon: np.ndarray
    sky_zenith: np.ndarray
    haze_m: float
    ev_auto: float
    exposure: ExposureSchedule
    flicker: bool
    pwm_hz: float
    duty: float
    lamp_radiance: float
    jpeg_quality: int | None


def sun_position(
    time_of_day_h: float, azimuth_deg: float | None = None, elevation_deg: float | None = None
) -> tuple[float, float]:
    """Sun ``(azimuth [deg] clockwise from north, elevation [deg])``.

    Unless given, a simple equinox model: rises in the east at 6 h, due south at 12 h at 55 deg,
    sets in the west at 18 h.
    """
    az = azimuth_deg if azimuth_deg is not None else 90.0 + (time_of_day_h - 6.0) * 15.0
    el = elevation_deg if elevation_deg is not None else 55.0 * math.sin(math.pi * (time_of_day_h - 6.0) / 12.0)
    return az % 360.0, el


def light_level(sun_elevation_deg: float) -> float:
    """Scene illumination relative to clear noon, from the sun's elevation (twilight falls off fast)."""
    if sun_elevation_deg >= 10.0:
        return min(1.0, 0.55 + 0.45 * math.sin(math.radians(sun_elevation_deg)) / math.sin(math.radians(55.0)))
    if sun_elevation_deg >= -6.0:  # civil twilight: 0.6 -> 0.003
        frac = (sun_elevation_deg + 6.0) / 16.0
        return 0.003 * (200.0**frac)
    return 0.003


def realise(conditions: Conditions) -> RealisedConditions:
    """The rendering numbers for ``conditions``."""
    az, el = sun_position(conditions.time_of_day_h, conditions.sun.azimuth_deg, conditions.sun.elevation_deg)
    factor, haze, grey = _WEATHER[conditions.weather]
    illum = light_level(el) * factor
    az_r, el_r = math.radians(az), math.radians(el)
    sun_dir = np.array([math.sin(az_r) * math.cos(el_r), math.cos(az_r) * math.cos(el_r), math.sin(el_r)])
    day_h, day_z = np.array([0.62, 0.72, 0.88]), np.array([0.22, 0.36, 0.70])
    grey_sky = np.array([0.62, 0.63, 0.65])
    sky_h = ((1 - grey) * day_h + grey * grey_sky) * illum
    sky_z = ((1 - grey) * day_z + grey * grey_sky * 0.85) * illum
    if el < 5.0:  # warm horizon at dusk and dawn
        sky_h = sky_h * np.array([1.25, 0.95, 0.7])
    # Auto exposure compensates part of the light loss, as real cameras do (night stays dark).
    ev_auto = float(np.clip(-math.log2(max(illum, 1e-4)) * 0.4, 0.0, 7.0))
    e = conditions.exposure
    schedule = ExposureSchedule(
        mode=e.mode,
        ev_mean=e.ev_mean + ev_auto,
        ev_std=e.ev_std,
        tau_s=e.tau_s,
        ev_start=e.ev_mean + ev_auto,
        ev_end=e.ev_end + ev_auto,
        ramp_duration_s=e.ramp_s,
        gain_db=e.gain_db,
    )
    fl = conditions.led_flicker
    return RealisedConditions(
        illumination=illum,
        night=illum < 0.05,
        sun_dir_world=sun_dir,
        sun_elevation_rad=el_r,
        sky_horizon=sky_h.astype(np.float32),
        sky_zenith=sky_z.astype(np.float32),
        haze_m=haze,
        ev_auto=ev_auto,
        exposure=schedule,
        flicker=fl.enabled,
        pwm_hz=fl.pwm_hz,
        duty=fl.duty,
        lamp_radiance=1.6,
        jpeg_quality=conditions.jpeg_quality,
    )
