"""Signal states and their mapping from SUMO's state characters.

SUMO mapping (DESIGN.md): ``r, s`` -> RED, ``u`` -> RED_YELLOW, ``y, Y`` -> YELLOW,
``g, G`` -> GREEN, ``o, O`` -> OFF (blinking or dark).
"""

from __future__ import annotations

import enum


class SignalState(enum.IntEnum):
    """The six states tlsim distinguishes for one signal (link or head)."""

    RED = 0
    YELLOW = 1
    RED_YELLOW = 2
    GREEN = 3
    OFF = 4
    UNKNOWN = 5

    @classmethod
    def from_sumo(cls, char: str) -> "SignalState":
        """Map one SUMO link-state character to a state (unknown chars -> UNKNOWN)."""
        return _SUMO_TO_STATE.get(char, cls.UNKNOWN)

    @property
    def stops_traffic(self) -> bool:
        """True when a vehicle must not cross the stop line (RED, RED_YELLOW)."""
        return self in (SignalState.RED, SignalState.RED_YELLOW)


_SUMO_TO_STATE = {
    "r": SignalState.RED,
    "s": SignalState.RED,
    "u": SignalState.RED_YELLOW,
    "y": SignalState.YELLOW,
    "Y": SignalState.YELLOW,
    "g": SignalState.GREEN,
    "G": SignalState.GREEN,
    "o": SignalState.OFF,
    "O": SignalState.OFF,
}


def states_from_sumo(state_string: str) -> list[SignalState]:
    """Map a whole SUMO ``getRedYellowGreenState`` string, one state per link index."""
    return [SignalState.from_sumo(c) for c in state_string]
