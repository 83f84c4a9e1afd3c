"""Type checks of ``TrafficLight-v0``'s ``config=``: every value a :class:`ConfigError` naming its key.

The env merges the user's config into :meth:`TrafficLightEnv.default_config` key by key; this
checks the result's types and ranges before anything is built, so that ``"time_limit_s": "60"``
or ``"action": None`` is one line naming the key, not a ``TypeError`` from deep inside.
"""

from __future__ import annotations

import math
from typing import Any

from tlsim.errors import ConfigError

#: Keys whose value may be ``None`` besides their default's type.
_NULLABLE = {"seed", "conditions", "perception_backend", "noise_params"}


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check(key: str, value: Any, default: Any) -> None:
    def bad(what: str, fix: str) -> None:
        raise ConfigError(f"TrafficLight-v0 config: {key} {value!r} {what}", fix)

    if value is None and key.split(".")[-1] in _NULLABLE:
        return
    if key == "seed":
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            bad("is not an integer >= 0", "pass a non-negative integer seed, or None")
    elif key == "ego_depart_s":
        pair = isinstance(value, (list, tuple)) and len(value) == 2 and all(_number(v) for v in value)
        if not (_number(value) or pair):
            bad("is not a time or a [lo, hi] range", "pass seconds >= 0, e.g. 10.0 or [0.0, 100.0]")
    elif key == "action.accelerations":
        if not isinstance(value, (list, tuple)) or not value or not all(_number(v) for v in value):
            bad("is not a list of finite accelerations", "pass e.g. [-4.0, 0.0, 2.0] (m/s^2)")
    elif isinstance(default, dict):
        if not isinstance(value, dict):
            bad("is not a mapping", f"pass a dict for {key} (keys: {', '.join(default) or 'any'})")
    elif isinstance(default, bool):
        if not isinstance(value, bool):
            bad("is not true or false", f"pass a bool for {key}")
    elif isinstance(default, (int, float)):
        if not _number(value):
            bad("is not a finite number", f"pass a number for {key}")
    elif isinstance(default, str) or default is None:
        if not isinstance(value, str) or not value:
            bad("is not a non-empty string", f"pass a name for {key}")


def check_config(config: dict, defaults: dict, prefix: str = "") -> None:
    """Raise :class:`ConfigError` for the first value of ``config`` whose type its default rules out."""
    for key, default in defaults.items():
        full = f"{prefix}{key}"
        value = config.get(key, default)
        _check(full, value, default)
        if isinstance(default, dict) and default and isinstance(value, dict):
            check_config(value, default, full + ".")
