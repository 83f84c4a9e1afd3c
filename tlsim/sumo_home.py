"""Locations of the SUMO installation shipped by the ``eclipse-sumo`` wheel.

No libsumo here: this only finds binaries (netconvert, netgenerate) and tools
(randomTrips.py) and builds the environment to run them with.
"""

from __future__ import annotations

import os
from pathlib import Path

from tlsim.errors import TlsimError


def sumo_home() -> Path:
    """The SUMO_HOME folder: ``$SUMO_HOME`` if set, else the eclipse-sumo package."""
    env = os.environ.get("SUMO_HOME")
    if env and Path(env, "bin").is_dir():
        return Path(env)
    try:
        import sumo  # lazy: the eclipse-sumo wheel (only a path holder) is optional when $SUMO_HOME is set
    except ImportError:
        raise TlsimError(
            "SUMO is not installed (package eclipse-sumo missing)",
            "run `make test` or `pip install eclipse-sumo==1.28.0`",
        ) from None
    return Path(sumo.SUMO_HOME)


def binary(name: str) -> Path:
    """Path of a SUMO executable such as ``netconvert``."""
    path = sumo_home() / "bin" / name
    if not path.exists():
        raise TlsimError(f"SUMO binary {name} not found under {path.parent}", "reinstall eclipse-sumo==1.28.0")
    return path


def tool(relpath: str) -> Path:
    """Path of a script under ``SUMO_HOME/tools`` such as ``randomTrips.py``."""
    path = sumo_home() / "tools" / relpath
    if not path.exists():
        raise TlsimError(f"SUMO tool {relpath} not found under {path.parent}", "reinstall eclipse-sumo==1.28.0")
    return path


def environment() -> dict[str, str]:
    """Environment for SUMO subprocesses: SUMO_HOME set, so XML validation and type maps work."""
    env = dict(os.environ)
    env["SUMO_HOME"] = str(sumo_home())
    return env


def game_dir() -> Path:
    """``SUMO_HOME/tools/game``: third-party networks with traffic lights shipped with SUMO."""
    return sumo_home() / "tools" / "game"
