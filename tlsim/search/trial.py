"""One trial: the case with the trial's values, run like a suite case, reduced to its margin.

This runs in a worker process (a spawned process on the local backend, a Ray worker on Ray), one
trial after another; the values are plain data so that every backend ships the same thing.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from tlsim.config import from_dict, load_yaml
from tlsim.errors import ConfigError, TlsimError
from tlsim.judge.margins import MARGINS, is_violation
from tlsim.search.space import apply
from tlsim.suite.case import Case, CaseSpec
from tlsim.suite.worker import run_case

#: The objective of a trial whose episode never met the objective's situation (no red ahead,
#: say): the worst value, so the sampler moves away from it.
NO_EXPOSURE = 1000.0

#: Result fields a trial keeps (the rest of the suite result is in the trial's case folder).
KEPT_METRICS = ("red_violations", "amber_violations", "collisions", "false_stops", "hard_brakes", "score")


def trial_case(case_path: str, values: dict, name: str) -> Case:
    """The case at ``case_path`` with ``values`` (``{dotted path: value}``) set, named ``name``.

    Paths inside it stay relative to the original case file. Raises :class:`ConfigError` when the
    values make an invalid case (the message names the field).
    """
    path = Path(case_path).resolve()
    data = apply(load_yaml(path), values)
    data["name"] = name
    spec = from_dict(CaseSpec, data, source=f"{path} with {values}")
    digest = hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]
    return Case(spec, path, digest)


def objective_value(margin: Optional[float]) -> float:
    """What the sampler minimises: the margin, or :data:`NO_EXPOSURE` when there is none."""
    return NO_EXPOSURE if margin is None else float(margin)


def violated(margins: dict) -> list[str]:
    """The names of the margins in ``margins`` that show a violation (:data:`MARGINS`), sorted."""
    return sorted(k for k, v in (margins or {}).items() if k in MARGINS and is_violation(k, v))


def run_trial(case_path: str, values: dict, name: str, out: str, objective: str, pipeline: str = "auto") -> dict:
    """Run one trial; never raises for the trial's own problem (that is ``status: error``).

    ``pipeline``: the loop's :attr:`~tlsim.loop.EpisodeSpec.pipeline` (the same result either way;
    ``auto`` renders and runs ViTLR in worker processes, about 2.4x faster on int8).

    Returns:
        ``{"name", "values", "status", "margin", "objective", "violation", "violations", "margins",
        "metrics", "reasons", "events", "artifacts", "wall_s"}``: ``violation`` is the objective's,
        ``violations`` every margin below its bound (:func:`violated`); ``artifacts`` are
        relative to ``out``.
    """
    base = {"name": name, "values": values}
    try:
        case = trial_case(case_path, values, name)
    except (ConfigError, ValueError) as err:
        return {**base, "status": "error", "reasons": [f"invalid case: {err}"], "margin": None, "violation": False}
    try:
        r = run_case(case, Path(out), video_on_failure=False, pipeline=pipeline)
    except TlsimError as err:  # run_case reports a case's problems itself; this is a runner bug
        return {**base, "status": "error", "reasons": [str(err)], "margin": None, "violation": False}
    metrics = r.get("metrics") or {}
    margins = metrics.get("margins") or {}
    margin = margins.get(objective)
    return {
        **base,
        "status": r["status"],
        "margin": margin,
        "objective": objective_value(margin),
        "violation": is_violation(objective, margin),
        "violations": violated(margins),
        "margins": margins,
        "metrics": {k: metrics.get(k) for k in KEPT_METRICS},
        "reasons": r.get("reasons", []),
        "events": [{k: e.get(k) for k in ("kind", "t_s", "state", "detail")} for e in r.get("events", [])],
        "artifacts": r.get("artifacts", {}),
        "wall_s": r.get("wall_s"),
    }


@dataclass(frozen=True)
class TrialJob:
    """One trial as a job for :class:`tlsim.suite.pool.IsolatedPool`: its case name, wall-clock
    limit [s], trial number and values."""

    name: str
    timeout_s: float
    number: int
    values: dict


def run_trial_job(job: TrialJob, out: str, case_path: str, objective: str, pipeline: str = "auto") -> dict:
    """The pool's target: :func:`run_trial` for ``job``."""
    return run_trial(case_path, job.values, job.name, out, objective, pipeline)


def as_trial(result: dict, job: TrialJob) -> dict:
    """A pool result as a trial result: an ``error`` made by the pool (a hung trial, a dead worker)
    gets the trial's values and no margin."""
    if "values" in result:
        return result
    return {**result, "values": job.values, "margin": None, "violation": False}
