"""``python -m tlsim.suite``: the red-light-violation regression suite.

Runs the seeded cases under tests/regression/ (YAML) in parallel processes or on Ray, writes each
result as it finishes (OUT/results/NAME.json; an interrupted run resumes where it stopped), then
OUT/junit.xml, OUT/report.md and OUT/report.html, and compares with the baseline. Exit status: 0,
1 when a case regressed against the baseline (one REGRESSION line each) or errored, 2 on a usage error.

Each case runs in an isolated worker within a wall-clock limit (default from its duration; a case's
timeout_s, or --case-timeout S). A case that times out or whose worker dies is an `error` (never a
pass), with its cause and last output (OUT/logs/NAME.log); the other cases go on. A resumed run
keeps errors unless --rerun-errors. --retries N re-runs errored cases (never failed ones): a case
that passes only on a retry is `flaky`, a regression unless the baseline says flaky. --repeat N
runs the selection N times in fresh processes (OUT/repeat-K) and names each case whose results
differ, with the first differing field.

With --agent FILE (the planner test kit): every case written for stop_line runs with FILE's agent
instead; the report sets its figures beside stop_line's baseline, and the exit status is 1 on any
red violation, collision or error (one UNSAFE line each).

Cases name agents by path: loading an agent file runs its code, so only run case folders you trust.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tlsim.errors import TlsimError
from tlsim.suite import repeat
from tlsim.suite.runner import DEFAULT_CASES, SuiteOptions, run_suite


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m tlsim.suite", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--cases", default=str(DEFAULT_CASES), help="folder of case YAML files (default tests/regression)")
    p.add_argument(
        "--filter",
        default="",
        metavar="EXPR",
        help="select cases: words with and/or/not, key:pattern for name, scene, agent, perception, backend, group, tag; "
        "'fast' = the fast subset (e.g. \"fast and perception:oracle\")",
    )
    p.add_argument("--workers", type=int, default=2, metavar="N", help="parallel worker processes (default 2)")
    p.add_argument(
        "--backend",
        default="local",
        choices=["local", "ray", "inline"],
        help="local: a pool of spawned processes; ray: a Ray cluster; inline: this process, one case after another (debugging)",
    )
    p.add_argument("--ray-address", default=None, help="Ray cluster address (default: start a local Ray)")
    p.add_argument(
        "--baseline", default=None, help="baseline JSON to compare against (e.g. tests/regression/baseline.json)"
    )
    p.add_argument(
        "--out",
        default=None,
        help="output folder (results, reports, artifacts; default out/suite, or out/planner/NAME)",
    )
    p.add_argument(
        "--agent",
        default=None,
        metavar="FILE",
        help="run your planner (a .py with make_agent(), or a name in agents/) in place of stop_line",
    )
    p.add_argument(
        "--all-agent-cases",
        action="store_true",
        help="with --agent: also the cases written for other agents (ignore_lights, oracle)",
    )
    p.add_argument("--update-baseline", action="store_true", help="write this run's outcomes into --baseline")
    p.add_argument("--fresh", action="store_true", help="ignore finished results in --out and rerun every case")
    p.add_argument("--no-video", action="store_true", help="do not rerun failing cases to record their video")
    p.add_argument(
        "--case-timeout",
        type=float,
        default=None,
        metavar="S",
        help="wall-clock limit of every case [s] (default: each case's timeout_s, else from its duration)",
    )
    p.add_argument(
        "--retries", type=int, default=0, metavar="N", help="re-run a case that errored up to N times (default 0)"
    )
    p.add_argument("--rerun-errors", action="store_true", help="on resume, run the cases that errored again")
    p.add_argument(
        "--repeat",
        type=int,
        default=1,
        metavar="N",
        help="run the selection N times in fresh processes and report any case whose results differ",
    )
    p.add_argument(
        "--pipeline",
        default="auto",
        choices=["auto", "on", "off"],
        help="each case's loop: auto/on renders and runs ViTLR in worker processes, off in one (the same results)",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.workers < 1:
            raise TlsimError(f"--workers {args.workers} is not positive", "pass --workers 1 or more")
        if args.case_timeout is not None and not 0 < args.case_timeout < float("inf"):
            raise TlsimError(
                f"--case-timeout {args.case_timeout} is not a positive number of seconds", "e.g. --case-timeout 600"
            )
        if args.retries < 0 or args.repeat < 1:
            raise TlsimError("--retries must be 0 or more and --repeat 1 or more", "e.g. --retries 1 --repeat 3")
        if args.repeat > 1 and args.update_baseline:
            raise TlsimError("--update-baseline with --repeat", "drop one of them: a baseline is written from one run")
        if args.update_baseline and not args.baseline:
            raise TlsimError("--update-baseline needs --baseline PATH", "add --baseline tests/regression/baseline.json")
        if args.agent is not None and args.update_baseline:
            raise TlsimError("--update-baseline with --agent", "the baseline records stop_line; drop one of them")
        if args.out is None:
            args.out = "out/suite" if args.agent is None else f"out/planner/{Path(args.agent).stem}"
        if args.agent is not None and args.baseline is None:
            args.baseline = str(Path(args.cases) / "baseline.json")
        opts = SuiteOptions(
            cases=args.cases,
            filter=args.filter,
            workers=args.workers,
            backend=args.backend,
            ray_address=args.ray_address,
            baseline=args.baseline,
            out=args.out,
            update_baseline=args.update_baseline,
            fresh=args.fresh,
            video_on_failure=not args.no_video,
            pipeline=args.pipeline,
            agent=args.agent,
            all_agent_cases=args.all_agent_cases,
            case_timeout_s=args.case_timeout,
            retries=args.retries,
            rerun_errors=args.rerun_errors,
        )
        if args.repeat > 1:
            return repeat.main(opts, args.repeat)
        outcome = run_suite(opts)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: finished cases are kept; run the same command again to resume", file=sys.stderr)
        return 130
    counts = {}
    for r in outcome.results:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    print(
        f"suite: {', '.join(f'{v} {k}' for k, v in sorted(counts.items()))} ({outcome.ran} run, {outcome.resumed} resumed) "
        f"in {outcome.wall_s:.0f} s; report {args.out}/report.html"
    )
    for r in outcome.results:
        if r["status"] in ("fail", "error", "flaky"):
            print(f"{r['status'].upper()} {r['name']}: {'; '.join(r.get('reasons', []))}")
    for line in outcome.regressions:
        print(line)
    if outcome.regressions:
        print(f"suite: {len(outcome.regressions)} regression(s) against {args.baseline or 'no baseline'}")
    if outcome.errors:
        print(
            f"suite: {len(outcome.errors)} case(s) errored (not judged; logs in {args.out}/logs); --rerun-errors runs them again"
        )
    for line in outcome.unsafe:
        print(f"UNSAFE {line}")
    if args.agent is not None:
        verdict = f"{len(outcome.unsafe)} unsafe case(s)" if outcome.unsafe else "no red violation, collision or error"
        print(f"planner {Path(args.agent).name}: {verdict} in {len(outcome.results)} cases")
    return outcome.exit_code


if __name__ == "__main__":
    sys.exit(main())
