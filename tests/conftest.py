"""Shared fixtures: scenes, SUMO tool paths and generated networks."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from tlsim import sumo_home


@pytest.fixture(scope="session")
def netgenerate_grid(tmp_path_factory) -> Path:
    """A 3x3 netgenerate grid with guessed traffic lights."""
    out = tmp_path_factory.mktemp("grid") / "grid.net.xml"
    subprocess.run([str(sumo_home.binary("netgenerate")), "--grid", "--grid.number", "3", "--grid.length", "200",
                    "--default.lanenumber", "2", "--tls.guess", "true", "--no-turnarounds", "true",
                    "--output-file", str(out)], check=True, capture_output=True, env=sumo_home.environment())
    return out


@pytest.fixture(scope="session")
def signal_free_net(tmp_path_factory) -> Path:
    """A netgenerate grid with no traffic lights at all."""
    out = tmp_path_factory.mktemp("nosignal") / "plain.net.xml"
    subprocess.run([str(sumo_home.binary("netgenerate")), "--grid", "--grid.number", "2", "--grid.length", "100",
                    "--output-file", str(out)], check=True, capture_output=True, env=sumo_home.environment())
    return out
