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


@dataclass
class SuiteOutcome:
    results: list
    regressions: list
    wall_s: float
    ran: int
    resumed: int
    unsafe: list = field(default_factory=list)

    @property
    def exit_code(self) -> int:
        """1 on a regression against the baseline, or (planner kit) on any red violation, collision or error."""
        return 1 if self.regressions or self.unsafe else 0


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


def _previous(out: Path, case: Case) -> Optional[dict]:
    """A finished result of this exact case file, if an earlier run left one (errors are redone)."""
    path = result_path(out, case.name)
    if not path.is_file():
        return None
    try:
        r = json.loads(path.read_text())
    except (json.JSONDecodeError, OSError):
        return None
    return r if r.get("digest") == case.digest and r.get("status") != "error" else None


def _select(opts: SuiteOptions) -> tuple[list[Case], Optional[Path]]:
    """The cases ``opts`` selects, and the planner file driving them (the test kit), if any."""
    pred = compile_filter(opts.filter)
    cases = [c for c in load_cases(opts.cases) if pred(c.spec)]
    if opts.agent is None:
        return cases, None
    agent = planner.resolve_agent(opts.agent)
    return [planner.with_agent(c, agent) for c in planner.select_cases(cases, opts.all_agent_cases)], agent


def _dispatch(opts: SuiteOptions, todo: list, out: str, on_result, agent: Optional[str]) -> None:
    """Run ``todo`` (``(name, case_path)`` pairs) on the backend ``opts`` names."""
    if opts.backend == "inline":
        backends.run_inline(todo, out, on_result, opts.video_on_failure, opts.pipeline, agent)
    elif opts.backend == "ray":
        backends.run_ray(
            todo, out, opts.workers, on_result, opts.ray_address, opts.video_on_failure, opts.pipeline, agent
        )
    else:
        backends.run_local(todo, out, opts.workers, on_result, opts.video_on_failure, opts.pipeline, agent)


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
        prev = None if opts.fresh else _previous(out, c)
        if prev is not None:
            results[c.name] = prev
        else:
            todo.append(c)
    # Longest first (stable, so equal costs keep file order); results are still reported in case order.
    todo = [(c.name, str(c.path)) for c in sorted(todo, key=estimated_cost, reverse=True)]
    resumed = len(results)
    say = (lambda *a: None) if opts.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    say(
        f"suite: {len(cases)} cases, {resumed} already done in {out}, running {len(todo)} on {opts.backend} with {opts.workers} workers"
    )

    def on_result(r: dict) -> None:
        case = by_name.get(r["name"])
        if case is not None:
            r.setdefault("digest", case.digest)
        atomic_write_text(result_path(out, r["name"]), json.dumps(r, indent=1, sort_keys=True))
        results[r["name"]] = r
        tail = f" ({'; '.join(r.get('reasons', []))[:160]})" if r["status"] != "pass" else ""
        say(f"  [{len(results)}/{len(cases)}] {r['status']:<7} {r['name']}  {r.get('wall_s', 0):.1f}s{tail}")

    if todo:
        _dispatch(opts, todo, str(out.resolve()), on_result, None if agent is None else str(agent))
    ordered = [results[c.name] for c in cases if c.name in results]
    base = bl.load_baseline(opts.baseline)
    # The baseline holds stop_line's outcomes: a planner is compared with it, not gated by it.
    regs = bl.regressions(ordered, base) if agent is None else []
    unsafe = [] if agent is None else [u for u in map(planner.unsafe, ordered) if u]
    wall = time.perf_counter() - t0
    counts = {s: sum(r["status"] == s for r in ordered) for s in ("pass", "fail", "error", "skipped")}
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
