"""``python -m tlsim.bench search``: TPE against random search, trials to the first violation.

Runs the search (:mod:`tlsim.search`) with each sampler and each seed on the same case, space and
trial budget, without reduction, and reports for each run the trial at which the first violation
came (1-based; ``None`` when none came within the budget) and the best margin. The mean counts a
run without a violation as ``budget + 1``, so a sampler that never finds one cannot look faster.
Each run resumes from its folder under ``--out``.
"""

from __future__ import annotations

import statistics
from pathlib import Path
from typing import Callable, Optional, Sequence

from tlsim.search.runner import SearchOptions, run_search

DEFAULT_CASE = "tests/search/cases/cross4_weak_stack.yaml"
DEFAULT_SPACE = "tests/search/cases/space_weak.yaml"


def bench_search(
    case: str = DEFAULT_CASE,
    space: str = DEFAULT_SPACE,
    trials: int = 30,
    seeds: Sequence[int] = (0, 1, 2),
    samplers: Sequence[str] = ("tpe", "random"),
    out: str = "out/bench_search",
    workers: int = 1,
    progress: Optional[Callable[[str], None]] = None,
) -> dict:
    """The figures: per sampler, per seed ``{"first_violation", "violations", "best_margin"}`` and the means."""
    result: dict = {"case": case, "space": space, "trials": trials, "seeds": list(seeds), "samplers": {}}
    for sampler in samplers:
        runs = {}
        for seed in seeds:
            opts = SearchOptions(
                case=case,
                space=space,
                trials=trials,
                out=str(Path(out) / f"{sampler}-{seed}"),
                workers=workers,
                sampler=sampler,
                seed=seed,
                reduce=False,
                quiet=True,
            )
            outcome = run_search(opts)
            best = outcome.best
            runs[str(seed)] = {
                "first_violation": outcome.first_violation,
                "violations": sum(bool(t.get("violation")) for t in outcome.trials),
                "best_margin": best["margin"] if best else None,
            }
            if progress:
                progress(f"search {sampler} seed {seed}: {runs[str(seed)]}")
        firsts = [r["first_violation"] or trials + 1 for r in runs.values()]
        result["samplers"][sampler] = {
            "runs": runs,
            "mean_trials_to_first_violation": round(statistics.mean(firsts), 2),
            "found_in": sum(r["first_violation"] is not None for r in runs.values()),
        }
    s = result["samplers"]
    if "tpe" in s and "random" in s:
        result["tpe_over_random_trials"] = round(
            s["tpe"]["mean_trials_to_first_violation"] / s["random"]["mean_trials_to_first_violation"], 3
        )
    return result
