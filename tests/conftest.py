"""Shared fixtures: scenes, SUMO tool paths and generated networks."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from tlsim import sumo_home
from tlsim.loop.scene_ref import NETGENERATE


def pytest_collection_modifyitems(config, items):
    """Group tests for ``pytest -n 2 --dist loadgroup`` (what ``make test`` runs).

    A module's tests stay on one worker so its module-scoped fixtures (a trained tiny model, a
    rendered episode) are built once, and every test of the session-scoped fast suite run
    (``fast_run``, minutes of closed-loop episodes) shares the one worker that runs it. Those go
    first: the longest group, started last, would leave the other worker idle at the end.
    Without xdist the marks do nothing.
    """

    def fast(item) -> bool:
        return "fast_run" in getattr(item, "fixturenames", ())

    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group("fast_run" if fast(item) else item.nodeid.split("::")[0]))
    items.sort(key=lambda item: not fast(item))  # stable: the fast-run tests first, the rest in order


@pytest.fixture(scope="session")
def netgenerate_grid(tmp_path_factory) -> Path:
    """A 3x3 netgenerate grid with guessed traffic lights."""
    out = tmp_path_factory.mktemp("grid") / "grid.net.xml"
    subprocess.run(
        [str(sumo_home.binary("netgenerate")), *NETGENERATE["grid3"], "--output-file", str(out)],  # netgenerate:grid3
        check=True,
        capture_output=True,
        env=sumo_home.environment(),
    )
    return out


@pytest.fixture(scope="session")
def signal_free_net(tmp_path_factory) -> Path:
    """A netgenerate grid with no traffic lights at all."""
    out = tmp_path_factory.mktemp("nosignal") / "plain.net.xml"
    subprocess.run(
        [
            str(sumo_home.binary("netgenerate")),
            "--grid",
            "--grid.number",
            "2",
            "--grid.length",
            "100",
            "--output-file",
            str(out),
        ],
        check=True,
        capture_output=True,
        env=sumo_home.environment(),
    )
    return out
