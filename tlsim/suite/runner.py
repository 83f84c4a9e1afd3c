"""Run a selection of cases, resume finished ones, compare with the baseline, write the reports."""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.suite import backends, planner, report
from tlsim.suite import baseline as bl
from tlsim.suite.case import Case, load_cases
from tlsim.suite.jobs import Job, default_timeout_s
from tlsim.suite.select import compile_filter

DEFAULT_CASES = Path(__file__).resolve().parents[2] / "tests" / "regression"


@dataclass(frozen=True)
class SuiteOptions:
    """What ``python -m tlsim.suite`` was asked to do (see its ``--help``)."""

    cases: str = str(DEFAULT_CASES)
    filter: str = ""
    workers: int = 2
    backend: str = "local"
    ray_address: Optional[str] = None
    baseline: Optional[str] = None
    out: str = "out/suite"
    update_baseline: bool = False
    fresh: bool = False
    video_on_failure: bool = True
    pipeline: str = "auto"
    quiet: bool = False
    agent: Optional[str] = None
    all_agent_cases: bool = False
    case_timeout_s: Optional[float] = None
    retries: int = 0
    rerun_errors: bool = False


@dataclass
class SuiteOutcome:
    results: list
    regressions: list
    wall_s: float
    ran: int
    resumed: int
    unsafe: list = field(default_factory=list)

    @property
    def errors(self) -> list:
        """The results whose case the suite could not finish (timeout, a dead worker, a runner bug)."""
        return [r for r in self.results if r["status"] == ERROR]

    @property
    def exit_code(self) -> int:
        """1 on a regression against the baseline, on any ``error``, or (planner kit) on any red
        violation or collision."""
        return 1 if self.regressions or self.unsafe or self.errors else 0


def result_path(out: Path, name: str) -> Path:
    return out / "results" / f"{name}.json"


#: Wall seconds per simulated second, roughly, by perception (and ViTLR backend), measured on
#: the 2-core machine from suite runs. Only the order matters: it schedules the slow cases first.
_COST_PER_SIM_S = {
    "none": 0.3,
    "gt-boxes": 1.5,
    ("vitlr", "onnx"): 3.0,
    ("vitlr", "int8"): 3.0,
    ("vitlr", "rknn"): 8.0,
}
_DEFAULT_DURATION_S = 60.0


def estimated_cost(case: Case) -> float:
    """A relative wall-time estimate of one case [s], used to dispatch the longest cases first.

    With cases handed out in file order, the slowest one (an rknn ViTLR case, whose INT8 build
    alone takes about a minute) often started last and ran alone while the other workers idled.
    """
    spec = case.spec
    if spec.perception.startswith("vitlr"):
        rate = _COST_PER_SIM_S.get(("vitlr", spec.backend), _COST_PER_SIM_S[("vitlr", "rknn")])
    else:
        rate = _COST_PER_SIM_S.get(spec.perception, _COST_PER_SIM_S["gt-boxes"])
    return rate * (spec.duration_s or _DEFAULT_DURATION_S)


ERROR, FLAKY = "error", "flaky"
STATUSES = ("pass", "fail", FLAKY, ERROR, "skipped")


def case_timeout_s(case: Case, override: Optional[float] = None) -> float:
    """A case's wall-clock limit [s]: ``--case-timeout``, else the case's ``timeout_s``, else a
    default from its simulated duration and perception (:func:`tlsim.suite.jobs.default_timeout_s`)."""
    if override is not None:
        return float(override)
    if case.spec.timeout_s is not None:
        return float(case.spec.timeout_s)
    return default_timeout_s(estimated_cost(case))


def finalize(result: dict) -> dict:
    """Apply the retry rule: a pass after an earlier attempt errored is ``flaky`` (a lost node
    alone, ``cause.kind == "node_lost"``, does not make a case flaky: the case did nothing wrong)."""
    attempts = result.get("attempts") or []
    blamed = [a for a in attempts if (a.get("cause") or {}).get("kind") != "node_lost"]
    if result["status"] != "pass" or not blamed:
        return result
    first = "; ".join(blamed[0].get("reasons", [])[:1])
    why = f"passed only on attempt {len(attempts) + 1} of {len(attempts) + 1}; attempt 1: {first}"
    return {**result, "status": FLAKY, "reasons": [why]}


def _case_fields(case: Case) -> dict:
    spec = case.spec
    return {
        "file": case.path.name,
        **{k: getattr(spec, k) for k in ("scene", "seed", "agent", "perception", "group", "fast", "description")},
        "tags": list(spec.tags),
        "expect": dict(spec.expect),
    }


def _attempt(result: dict) -> dict:
    """What a later result keeps of an earlier, errored attempt."""
    return {k: result[k] for k in ("status", "reasons", "cause", "wall_s") if k in result}


def _previous(out: Path, case: Case, rerun_errors: bool = False) -> Optional[dict]:
    """A finished result of this exact case file, if an earlier run left one (an ``error`` counts as
    finished unless ``rerun_errors``)."""
    path = result_path(out, case.name)
    if not path.is_file():
        return None
    try:
        r = json.loads(path.read_text())
    except (json.JSONDecodeError, OSError):
        return None
    if r.get("digest") != case.digest or (rerun_errors and r.get("status") == ERROR):
        return None
    return r


def _select(opts: SuiteOptions) -> tuple[list[Case], Optional[Path]]:
    """The cases ``opts`` selects, and the planner file driving them (the test kit), if any."""
    pred = compile_filter(opts.filter)
    cases = [c for c in load_cases(opts.cases) if pred(c.spec)]
    if opts.agent is None:
        return cases, None
    agent = planner.resolve_agent(opts.agent)
    return [planner.with_agent(c, agent) for c in planner.select_cases(cases, opts.all_agent_cases)], agent


def _dispatch(opts: SuiteOptions, todo: list[Job], out: str, on_result, agent: Optional[str]) -> None:
    """Run ``todo`` on the backend ``opts`` names."""
    options = (opts.video_on_failure, opts.pipeline, agent)
    if opts.backend == "inline":
        backends.run_inline(todo, out, on_result, options)
    elif opts.backend == "ray":
        backends.run_ray(todo, out, opts.workers, on_result, opts.ray_address, options)
    else:
        backends.run_local(todo, out, opts.workers, on_result, options)


def _run_with_retries(opts: SuiteOptions, todo: list[Job], out: str, on_result, agent, say) -> None:
    """Run ``todo``, then re-run the cases that errored (never those that failed) up to ``opts.retries`` times."""
    earlier: dict[str, list] = {}
    errored: dict[str, dict] = {}

    def collect(r: dict) -> None:
        if r["name"] in earlier:
            r = {**r, "attempts": earlier[r["name"]] + list(r.get("attempts", []))}
        r = finalize(r)
        if r["status"] == ERROR:
            errored[r["name"]] = r
        on_result(r)

    _dispatch(opts, todo, out, collect, agent)
    for k in range(opts.retries):
        again = [j for j in todo if j.name in errored]
        if not again:
            return
        say(f"suite: retry {k + 1} of {opts.retries}: {len(again)} errored case(s)")
        for j in again:
            earlier[j.name] = list(errored[j.name].get("attempts", [])) + [_attempt(errored.pop(j.name))]
        _dispatch(opts, again, out, collect, agent)


def run_suite(opts: SuiteOptions) -> SuiteOutcome:
    """Run the suite; returns results (in case order), regression lines and counts."""
    t0 = time.perf_counter()
    out = Path(opts.out)
    out.mkdir(parents=True, exist_ok=True)
    cases, agent = _select(opts)
    if not cases:
        raise TlsimError(f"--filter {opts.filter!r} selects no case in {opts.cases}", "loosen the filter")
    by_name = {c.name: c for c in cases}
    results: dict[str, dict] = {}
    todo = []
    for c in cases:
        prev = None if opts.fresh else _previous(out, c, opts.rerun_errors)
        if prev is not None:
            results[c.name] = prev
        else:
            todo.append(c)
    # Longest first (stable, so equal costs keep file order); results are still reported in case order.
    todo = [
        Job(c.name, str(c.path), case_timeout_s(c, opts.case_timeout_s))
        for c in sorted(todo, key=estimated_cost, reverse=True)
    ]
    resumed = len(results)
    say = (lambda *a: None) if opts.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    say(
        f"suite: {len(cases)} cases, {resumed} already done in {out}, running {len(todo)} on {opts.backend} with {opts.workers} workers"
    )

    def on_result(r: dict) -> None:
        case = by_name.get(r["name"])
        if case is not None:
            r.setdefault("digest", case.digest)
            for key, value in _case_fields(case).items():  # an error result made outside the worker
                r.setdefault(key, value)
        atomic_write_text(result_path(out, r["name"]), json.dumps(r, indent=1, sort_keys=True))
        results[r["name"]] = r
        tail = f" ({'; '.join(r.get('reasons', []))[:160]})" if r["status"] != "pass" else ""
        say(f"  [{len(results)}/{len(cases)}] {r['status']:<7} {r['name']}  {r.get('wall_s', 0):.1f}s{tail}")

    if todo:
        _run_with_retries(opts, todo, str(out.resolve()), on_result, None if agent is None else str(agent), say)
    ordered = [results[c.name] for c in cases if c.name in results]
    base = bl.load_baseline(opts.baseline)
    # The baseline holds stop_line's outcomes: a planner is compared with it, not gated by it.
    regs = bl.regressions(ordered, base) if agent is None else []
    unsafe = [] if agent is None else [u for u in map(planner.unsafe, ordered) if u]
    wall = time.perf_counter() - t0
    counts = {s: sum(r["status"] == s for r in ordered) for s in STATUSES}
    meta = {
        "counts": ", ".join(f"{v} {k}" for k, v in counts.items()) + f" of {len(ordered)} cases",
        "wall_s": wall,
        "backend": opts.backend,
        "baseline": opts.baseline,
    }
    if agent is not None:
        rows = planner.comparison(ordered, base)
        meta["planner"] = planner.comparison_markdown(rows, agent.name)
        meta["planner_html"] = planner.comparison_html(rows, agent.name)
    report.write_junit(out / "junit.xml", ordered)
    report.write_markdown(out / "report.md", ordered, regs, meta)
    report.write_html(out / "report.html", out, ordered, regs, meta)
    if opts.update_baseline and opts.baseline and agent is None:
        bl.write_baseline(opts.baseline, ordered, base)
        say(f"suite: baseline {opts.baseline} updated with {len(ordered)} cases")
    return SuiteOutcome(ordered, regs, wall, len(todo), resumed, unsafe)
