"""The agent interface: an observation in, a longitudinal acceleration [m/s^2] out.

An agent file (``agents/stop_line.py``, or any path) defines ``make_agent(**kwargs) -> Agent``.
Loading an agent by path runs that file's code: only load files you trust.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Protocol

from tlsim.errors import TlsimError
from tlsim.signals import SignalState
from tlsim.userfile import load_factory


@dataclass(frozen=True)
class Observation:
    """What a planner sees at one step.

    Attributes:
        t_s: simulation time [s].
        speed_mps, accel_mps2: ego speed [m/s] and last acceleration [m/s^2].
        stop_distance_m: front bumper to the next signalized stop line on the route [m] (from
            the HD map and localization), ``None`` when there is none ahead; negative (down to
            -3 m) just after the bumper crossed a line, which still governs the ego there.
        signal_state: the ego-lane signal state (perceived, or true for oracle agents).
        signal_confidence: in [0, 1]. signal_age_s: seconds since it was last confirmed.
        leader_gap_m, leader_speed_mps: bumper gap [m] and speed [m/s] of the vehicle ahead, ``None`` if none.
        speed_limit_mps: speed limit of the current lane [m/s].
        yellow_s: the programmed yellow time of the signal group governing the next stop line
            [s] (the HD map's ``SignalGroup.yellow_s``), ``None`` when the map does not know it.
    """

    t_s: float
    speed_mps: float
    accel_mps2: float
    stop_distance_m: Optional[float]
    signal_state: SignalState
    signal_confidence: float
    signal_age_s: float
    leader_gap_m: Optional[float]
    leader_speed_mps: Optional[float]
    speed_limit_mps: float
    yellow_s: Optional[float] = None


class Agent(Protocol):
    """A planner. ``wants_ground_truth`` agents get the true signal state in their observation."""

    name: str
    wants_ground_truth: bool

    def reset(self) -> None: ...

    def act(self, obs: Observation) -> float: ...


AGENTS_DIR = Path(__file__).resolve().parents[2] / "agents"


def load_agent(name_or_path: str, **kwargs) -> Agent:
    """Load an agent from ``agents/NAME.py`` or a file path (this runs the file's code)."""
    path = Path(name_or_path)
    if not path.suffix:
        path = AGENTS_DIR / f"{name_or_path}.py"
    if not path.is_file():
        names = ", ".join(sorted(p.stem for p in AGENTS_DIR.glob("*.py") if not p.stem.startswith("_")))
        raise TlsimError(f"agent '{name_or_path}' not found", f"use one of: {names}, or a path to an agent .py file")
    factory = load_factory(path, "agent", "make_agent")
    agent = factory(**kwargs)
    for attr in ("act", "reset"):
        if not callable(getattr(agent, attr, None)):
            raise TlsimError(f"agent from {path} has no {attr}() method", "implement the Agent interface (reset, act)")
    if not hasattr(agent, "wants_ground_truth"):
        agent.wants_ground_truth = False
    if not hasattr(agent, "name"):
        agent.name = path.stem
    return agent


def checked_action(value, agent_name: str) -> float:
    """The agent's acceleration as a float; NaN, inf or non-numbers are a clear error."""
    try:
        a = float(value)
    except (TypeError, ValueError):
        raise TlsimError(
            f"agent {agent_name} returned {value!r}, not a number", "return an acceleration in m/s^2"
        ) from None
    if not math.isfinite(a):
        raise TlsimError(
            f"agent {agent_name} returned a non-finite acceleration ({a})", "return a finite acceleration in m/s^2"
        )
    return a
