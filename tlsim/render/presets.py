"""Named sensing-condition presets (``--conditions night`` etc.), applied on top of a scene's conditions."""

from __future__ import annotations

import math
from dataclasses import replace

from tlsim.config import from_dict, load_yaml
from tlsim.errors import TlsimError
from tlsim.scenes.schema import Conditions, ExposureSpec, FlickerSpec, SunSpec

PRESETS = ("day", "dusk", "night", "glare", "overexposed", "underexposed", "flicker", "rain", "overcast")


def apply_preset(name: str, base: Conditions, heading_rad: float = 0.0) -> Conditions:
    """``base`` changed to the named preset; ``heading_rad`` is the ego's heading (glare puts the sun ahead)."""
    calm = ExposureSpec(mode="constant", ev_mean=0.0)
    steady = FlickerSpec(enabled=False)
    if name == "day":
        return replace(base, time_of_day_h=13.0, exposure=calm, led_flicker=steady, weather="clear")
    if name == "dusk":
        return replace(base, time_of_day_h=18.2, exposure=calm, led_flicker=steady)
    if name == "night":
        return replace(base, time_of_day_h=22.5, exposure=calm, led_flicker=steady)
    if name == "glare":
        az = (90.0 - math.degrees(heading_rad)) % 360.0
        return replace(
            base, time_of_day_h=18.0, sun=SunSpec(azimuth_deg=az, elevation_deg=4.0), exposure=calm, led_flicker=steady
        )
    if name == "overexposed":
        return replace(
            base, time_of_day_h=13.0, exposure=ExposureSpec(mode="constant", ev_mean=2.5), led_flicker=steady
        )
    if name == "underexposed":
        return replace(
            base, time_of_day_h=13.0, exposure=ExposureSpec(mode="constant", ev_mean=-2.5), led_flicker=steady
        )
    if name == "flicker":
        return replace(
            base,
            time_of_day_h=12.0,
            exposure=ExposureSpec(mode="constant", ev_mean=-2.0),
            led_flicker=FlickerSpec(enabled=True, pwm_hz=100.0, duty=0.35),
        )
    if name in ("rain", "overcast"):
        return replace(base, weather=name)
    raise TlsimError(
        f"unknown conditions preset '{name}'", f"use one of: {', '.join(PRESETS)}, or a YAML file of conditions"
    )


def load_conditions(spec: str, base: Conditions, heading_rad: float = 0.0) -> Conditions:
    """A preset name, or a YAML file holding a ``conditions`` mapping (the ``scene.yaml`` schema)."""
    if spec.endswith((".yaml", ".yml")):
        data = load_yaml(spec)
        if isinstance(data, dict) and "conditions" in data and len(data) == 1:
            data = data["conditions"]
        return from_dict(Conditions, data, source=spec)
    return apply_preset(spec, base, heading_rad)
