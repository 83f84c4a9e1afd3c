"""``python -m tlsim.search``: search a case's parameters for violations and write them as cases.

    python -m tlsim.search --case tests/regression/X.yaml --space space.yaml --trials N \
        [--workers N] [--backend local|ray] [--sampler tpe|random] [--seed S] --out out/search \
        [--add-to tests/regression/found/]

The space file and the margins are documented in tlsim.search.space and tlsim.judge.margins. The
study is in OUT/study.db: the same command resumes an interrupted search. A trial fails when it
violates the objective's margin or any other (a false go found while searching for reds is a
failure too). Exit status: 0 when no trial failed, 1 when one did (its reduced case, expecting the
safe outcome of each margin it violated, is in OUT/found/ and, with --add-to, there too), 2 on a
usage error.
"""

from __future__ import annotations

import argparse
import sys

from tlsim.errors import TlsimError
from tlsim.search.runner import SearchOptions, run_search


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m tlsim.search", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--case", required=True, help="the regression case YAML to search around")
    p.add_argument("--space", required=True, help="the space YAML (objective and parameters)")
    p.add_argument("--trials", type=int, required=True, help="trials in the study (a resumed study counts its own)")
    p.add_argument("--workers", type=int, default=1, help="trials at a time (default 1)")
    p.add_argument("--backend", default="local", choices=["local", "ray"], help="spawned processes, or Ray Tune")
    p.add_argument("--ray-address", default=None, help="Ray cluster address (default: start a local Ray)")
    p.add_argument("--sampler", default="tpe", choices=["tpe", "random"])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/search", help="the study, trials, found cases and report.html")
    p.add_argument(
        "--add-to", default=None, metavar="DIR", help="also write found cases here (e.g. tests/regression/found/)"
    )
    p.add_argument(
        "--trial-timeout",
        type=float,
        default=None,
        metavar="S",
        help="wall-clock limit of a trial [s] (default: the suite's limit for the case)",
    )
    p.add_argument(
        "--pipeline",
        default="auto",
        choices=["auto", "on", "off"],
        help="each trial's loop: auto/on renders and runs ViTLR in worker processes, off in one (the same results)",
    )
    p.add_argument("--no-reduce", action="store_true", help="do not reduce failures or write cases")
    p.add_argument(
        "--reduce-max", type=int, default=5, help="reduce at most this many failures, worst first (default 5)"
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    opts = SearchOptions(
        case=args.case,
        space=args.space,
        trials=args.trials,
        out=args.out,
        workers=args.workers,
        backend=args.backend,
        sampler=args.sampler,
        seed=args.seed,
        add_to=args.add_to,
        reduce=not args.no_reduce,
        reduce_max=args.reduce_max,
        ray_address=args.ray_address,
        trial_timeout_s=args.trial_timeout,
        pipeline=args.pipeline,
    )
    try:
        outcome = run_search(opts)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted: finished trials are in the study; run the same command again to resume", file=sys.stderr)
        return 130
    best = outcome.best
    n = sum(bool(t.get("violation")) for t in outcome.trials)
    other = sum(bool(t.get("violations")) and not t.get("violation") for t in outcome.trials)
    print(
        f"search: {len(outcome.trials)} trials, {n} violating (first at trial {outcome.first_violation or '-'}), "
        f"{other} violating another margin only, "
        f"best {best['margin'] if best else None} at trial {best['number'] if best else '-'}; report {args.out}/report.html"
    )
    for path in outcome.written:
        print(f"FOUND {path}")
    return 1 if n or other else 0


if __name__ == "__main__":
    sys.exit(main())
