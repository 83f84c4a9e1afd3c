"""Errors that carry a one-line message naming the problem and the fix.

Every user-facing failure (bad scene file, network, weights, config, action) is
raised as a :class:`TlsimError`. The CLIs catch it and print ``str(err)``: one
line, no traceback.
"""

from __future__ import annotations


class TlsimError(Exception):
    """Base class for user-facing errors.

    Args:
        problem: what is wrong, naming the file, key or value involved.
        fix: what the user should do about it.
    """

    def __init__(self, problem: str, fix: str = "") -> None:
        self.problem = problem
        self.fix = fix
        super().__init__(self.one_line())

    def one_line(self) -> str:
        text = " ".join(self.problem.split())
        if self.fix:
            text += " -- fix: " + " ".join(self.fix.split())
        return text


class ConfigError(TlsimError):
    """A config or scene.yaml is malformed, has unknown keys or bad values."""


class SceneError(TlsimError):
    """A scene cannot be found or its files are missing or malformed."""


class NetworkError(TlsimError):
    """A SUMO network is missing, malformed or has no traffic lights."""


class TrafficError(TlsimError):
    """SUMO failed at run time (start, step, ego insertion)."""
