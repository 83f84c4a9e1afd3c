"""pytest plugin: run tlsim's regression cases against your planner from your own tests.

Installed with tlsim and registered as a ``pytest11`` entry point, so its fixtures are there in
any pytest session of an environment that has tlsim::

    def test_my_planner_stops_at_red(tlsim_case):
        run = tlsim_case("cross4_red_arrival", agent="my_planner.py")
        assert run.red_violations == 0 and run.collisions == 0
        assert run.stopped_correctly >= 1

``tlsim_case(name, agent=...)`` runs the catalogue case ``name`` (``tests/regression``, or
``cases=`` another folder) in this process and returns a :class:`CaseRun` with the judge's
figures. ``agent`` is an agent file (a ``.py`` with ``make_agent(**kwargs)``), a name from
``agents/``, an agent object (``reset()`` and ``act(observation) -> acceleration [m/s^2]``), or
``None`` for the case's own agent. With an agent, the case is judged as the planner test kit judges
it (:mod:`tlsim.suite.planner`: ``passed`` means no red violation and no collision, and the case's
own expectations for ``stop_line`` come back as ``notes``). The episode's files (``profile.png``,
``thumb.png``) go under pytest's ``tmp_path``. Nothing is imported until a fixture runs.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import pytest

from tlsim.errors import ConfigError


@dataclass(frozen=True)
class CaseRun:
    """One case's outcome. Metric names are attributes: ``run.red_violations``, ``run.score``, ...

    Attributes:
        name: the case.
        status: ``pass``, ``fail``, ``error`` or ``skipped`` (a model not available).
        reasons: why it did not pass.
        notes: with an agent, the case's own expectations the planner's episode did not show.
        metrics: the judge's and the selector's figures (counts; ``score`` and ``route_completion``
            in 0..1; ``selector_accuracy``).
        events: the judge's events (``kind``, ``t_s`` [s], ``state``, ``detail``, ...).
        folder: where the episode's files are.
        result: the suite's whole result dict.
    """

    name: str
    status: str
    reasons: list
    notes: list
    metrics: dict
    events: list
    folder: Path
    result: dict = field(repr=False)

    @property
    def passed(self) -> bool:
        return self.status == "pass"

    def __getattr__(self, key: str) -> Any:
        metrics = self.__dict__.get("metrics") or {}
        if key in metrics:
            return metrics[key]
        raise AttributeError(f"CaseRun has no attribute or metric {key!r} (metrics: {', '.join(sorted(metrics))})")


def run_case(
    name: str,
    agent=None,
    *,
    out: Path,
    cases: Optional[str | Path] = None,
    pipeline: str = "off",
) -> CaseRun:
    """Run the case ``name`` with ``agent`` (see the module docstring); files go under ``out``.

    Raises:
        tlsim.errors.ConfigError: no case of that name, or no such agent file.
    """
    # lazy: the plugin loads in every pytest session; the suite and the loop only when a case runs
    from tlsim.suite import case, planner, runner, worker

    folder = Path(cases) if cases is not None else runner.DEFAULT_CASES
    by_name = {c.name: c for c in case.load_cases(folder)}
    if name not in by_name:
        close = difflib.get_close_matches(name, by_name, n=1)
        hint = f"did you mean '{close[0]}'?" if close else f"see the cases under {folder}"
        raise ConfigError(f"no regression case named '{name}' in {folder}", hint)
    path = obj = None
    if isinstance(agent, (str, Path)):
        path = str(planner.resolve_agent(str(agent)))
    elif agent is not None:
        obj = agent
    r = worker.run_case(by_name[name], Path(out), False, pipeline, agent=path, agent_object=obj)
    return CaseRun(
        name=r["name"],
        status=r["status"],
        reasons=list(r.get("reasons", [])),
        notes=list(r.get("notes", [])),
        metrics=dict(r.get("metrics") or {}),
        events=list(r.get("events", [])),
        folder=worker.case_dir(Path(out), r["name"]),
        result=r,
    )


@pytest.fixture
def tlsim_case(tmp_path: Path) -> Callable[..., CaseRun]:
    """``tlsim_case(name, agent=None, cases=None, pipeline="off") -> CaseRun``: run one regression case."""

    def run(name: str, agent=None, *, cases=None, pipeline: str = "off") -> CaseRun:
        return run_case(name, agent, out=tmp_path / "tlsim", cases=cases, pipeline=pipeline)

    return run
