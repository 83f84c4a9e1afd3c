"""Ray and local backends give identical results on a small subset."""

import pytest

from tlsim.suite.runner import SuiteOptions, run_suite
from tlsim.suite.worker import comparable

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install -e '.[ray]')")

SUBSET = "name:cross4_red_oracle_agent or name:cross4_red_ignore_lights"


def _run(tmp_path, backend, flt):
    out = run_suite(SuiteOptions(filter=flt, workers=2, backend=backend, out=str(tmp_path / backend), quiet=True))
    return {r["name"]: comparable(r) for r in out.results}


def test_ray_matches_local_without_camera(tmp_path):
    local, remote = _run(tmp_path, "local", SUBSET), _run(tmp_path, "ray", SUBSET)
    assert len(local) == 2 and local == remote


@pytest.mark.slow
def test_ray_matches_local_with_camera(tmp_path):
    flt = "name:cross4_red_arrival or name:cross4_missing_signal_red"
    local, remote = _run(tmp_path, "local", flt), _run(tmp_path, "ray", flt)
    assert len(local) == 2 and local == remote
