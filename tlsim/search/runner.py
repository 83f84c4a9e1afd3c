"""A whole search: the study, the trials, the reduction of failures, the cases and the report."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Optional

from tlsim.config import load_yaml
from tlsim.errors import ConfigError, TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.search import reduce, report, study
from tlsim.search.space import load_space, nominal
from tlsim.search.trial import TrialJob, as_trial, run_trial_job, violated
from tlsim.suite.case import load_case
from tlsim.suite.pool import IsolatedPool
from tlsim.suite.runner import case_timeout_s


@dataclass(frozen=True)
class SearchOptions:
    """What ``python -m tlsim.search`` was asked to do (see its ``--help``)."""

    case: str
    space: str
    trials: int
    out: str = "out/search"
    workers: int = 1
    backend: str = "local"
    sampler: str = "tpe"
    seed: int = 0
    add_to: Optional[str] = None
    reduce: bool = True
    reduce_max: int = 5
    ray_address: Optional[str] = None
    quiet: bool = False
    trial_timeout_s: Optional[float] = None
    pipeline: str = "auto"


@dataclass
class SearchOutcome:
    trials: list
    failures: list = field(default_factory=list)
    written: list = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def best(self) -> Optional[dict]:
        scored = [t for t in self.trials if t.get("status") != "error" and t.get("objective") is not None]
        return min(scored, key=lambda t: (t["objective"], t["number"])) if scored else None

    @property
    def first_violation(self) -> Optional[int]:
        """The number of trials run up to and including the first violating one (1-based), or None."""
        hits = [t["number"] for t in self.trials if t.get("violation")]
        return min(hits) + 1 if hits else None


def command(opts: SearchOptions) -> str:
    parts = ["python -m tlsim.search", f"--case {opts.case}", f"--space {opts.space}", f"--trials {opts.trials}"]
    parts += [f"--sampler {opts.sampler}", f"--seed {opts.seed}", f"--out {opts.out}"]
    return " ".join(parts)


def _check(opts: SearchOptions) -> None:
    if opts.trials < 1 or opts.workers < 1 or opts.reduce_max < 0:
        raise TlsimError("--trials and --workers must be >= 1, --reduce-max >= 0", "pass positive numbers")
    if opts.trial_timeout_s is not None and not 0 < opts.trial_timeout_s < float("inf"):
        raise TlsimError(f"--trial-timeout {opts.trial_timeout_s} is not a positive number of seconds", "e.g. 900")
    if opts.backend not in ("local", "ray"):
        raise TlsimError(f"--backend {opts.backend!r} is unknown", "use local or ray")
    if opts.sampler not in study.SAMPLERS:
        raise TlsimError(f"--sampler {opts.sampler!r} is unknown", f"use one of: {', '.join(study.SAMPLERS)}")


def search_identity(opts: SearchOptions) -> dict:
    """What makes two searches the same one: the case and the space by content (so that a study
    copied to another checkout or machine resumes), the sampler and the seed."""
    case = Path(opts.case)
    return {
        "case_file": case.name,
        "case": load_yaml(case),
        "space": load_yaml(Path(opts.space)),
        "sampler": opts.sampler,
        "seed": opts.seed,
    }


def _claim(out: Path, identity: dict) -> None:
    """Write (or check) ``out/search.json``: one folder holds one search, which it resumes."""
    path = out / "search.json"
    if path.is_file():
        old = json.loads(path.read_text())
        if {k: old.get(k) for k in identity} != identity:
            raise ConfigError(
                f"{out} holds another search ({old.get('case_file', old.get('case'))}, sampler {old.get('sampler')},"
                f" seed {old.get('seed')})",
                "pass another --out, or remove the folder to start afresh",
            )
        return
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(identity, indent=1, sort_keys=True))


def run_search(opts: SearchOptions) -> SearchOutcome:
    """Run (or resume) the search, reduce its failures and write the cases and ``report.html``."""
    _check(opts)
    t0 = time.perf_counter()
    space = load_space(opts.space)
    case = load_case(opts.case)
    out = Path(opts.out)
    _claim(out, search_identity(opts))
    say = (lambda *a: None) if opts.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    name = f"{case.name}-{opts.sampler}-{opts.seed}"
    the_study, storage = study.open_study(out, name, opts.sampler, opts.seed)

    def on_result(r: dict) -> None:
        flag = "VIOLATION" if r.get("violation") else r["status"]
        others = [k for k in _violations(r) if k != space.objective]
        flag += f" (also violates {', '.join(others)})" if others else ""
        say(f"  trial {r['number']:>4}: {space.objective} {r.get('margin')}  {flag}  {json.dumps(r['values'])}")

    case_path = str(case.path)
    say(f"search: {case.name}, {opts.trials} trials, {opts.sampler} seed {opts.seed}, {opts.backend} x {opts.workers}")
    timeout = case_timeout_s(case, opts.trial_timeout_s)
    if opts.backend == "local":
        study.run_local(
            the_study, space, case_path, case.name, opts.trials, opts.workers, out, on_result, timeout, opts.pipeline
        )
    else:
        sampler = study.make_sampler(opts.sampler, opts.seed)
        study.run_ray(
            name, sampler, storage, space, case_path, case.name, opts.trials, opts.workers, out, on_result,
            opts.ray_address, opts.pipeline, timeout,
        )  # fmt: skip
    trials = [json.loads(p.read_text()) for p in study.trial_files(out)]
    outcome = SearchOutcome(trials=sorted(trials, key=lambda t: t["number"]))
    if opts.reduce:
        _reduce_all(opts, space, case, outcome, out, say, timeout)
    outcome.wall_s = time.perf_counter() - t0
    report.write_report(out, opts, space, outcome, command(opts))
    return outcome


def _violations(trial: dict) -> list[str]:
    """The margins a trial violates (older trial files lack the list: it is read from their margins)."""
    if "violations" in trial:
        return list(trial["violations"])
    return violated(trial.get("margins") or {})


def still_violates(attempt: dict, trial: dict) -> bool:
    """Whether a reduction's ``attempt`` still shows every violation the found ``trial`` showed.

    Every one, not any one: a trial with an amber violation and a false go, reduced while either
    remained, kept the false go alone (the T-junction study's trial 100, docs/experiments.md 14.10).
    """
    return set(_violations(trial)) <= set(_violations(attempt))


def _reduce_all(opts: SearchOptions, space, case, outcome: SearchOutcome, out: Path, say, timeout_s: float) -> None:
    """Reduce the worst ``reduce_max`` violating trials and write each as a case (and ``--add-to``)."""
    # The objective's violations first, worst first; then trials that violate another margin only.
    failing = sorted(
        (t for t in outcome.trials if _violations(t)),
        key=lambda t: (not t.get("violation"), t["margin"] if t.get("violation") else 0.0, t["number"]),
    )
    base = nominal(load_yaml(case.path), space)
    found_dir = out / "found"
    extra = Path(opts.add_to) if opts.add_to else None
    options = (str(case.path), space.objective, opts.pipeline)
    with IsolatedPool(str(out / "reduce"), 1, run_trial_job, options) as pool:
        for t in failing[: opts.reduce_max]:
            count = [0]

            def still_fails(values: dict, t=t, count=count) -> tuple[bool, dict]:
                count[0] += 1
                job = TrialJob(f"{case.name}__t{t['number']:04d}_r{count[0]}", timeout_s, t["number"], values)
                got: list = []
                pool.run([job], got.append)
                r = as_trial(got[0], job)
                return still_violates(r, t), r

            values, steps = reduce.reduce_failure(t["values"], base, still_fails)
            name = f"found_{case.name}_{opts.sampler}{opts.seed}_t{t['number']:04d}"
            how = command(opts) + f"  (trial {t['number']})"
            shown = {k: (t.get("margins") or {}).get(k) for k in _violations(t)}
            record = {"trial": t["number"], "margin": t["margin"], "violations": shown, "values": values}
            record.update(steps=steps, name=name)
            for folder in filter(None, (found_dir, extra)):
                text = reduce.found_case(str(case.path), values, name, shown, how, folder)
                path = reduce.write_case(folder, name, text)
                outcome.written.append(str(path))
                record.setdefault("cases", []).append(str(path))
            outcome.failures.append(record)
            say(
                f"  reduced trial {t['number']}: {len(values)} -> {sum(values[k] != base.get(k) for k in values)} departures; {name}"
            )
    atomic_write_text(out / "failures.json", json.dumps(outcome.failures, indent=1, default=str))


def options_dict(opts: SearchOptions) -> dict:
    return asdict(opts)
