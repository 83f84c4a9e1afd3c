"""The fast subset of the regression suite, run once per test session (spawned worker processes)."""

from __future__ import annotations

import pytest

from tlsim.suite.runner import DEFAULT_CASES, SuiteOptions, run_suite

BASELINE = DEFAULT_CASES / "baseline.json"
#: The fast subset of ``make test``: the cases marked ``fast: true`` (gt-boxes/no perception, plus
#: ViTLR-3 on the int8 backend).
FAST_FILTER = "fast"


@pytest.fixture(scope="session")
def fast_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("suite")
    outcome = run_suite(SuiteOptions(filter=FAST_FILTER, workers=2, baseline=str(BASELINE), out=str(out), quiet=True))
    return out, outcome
