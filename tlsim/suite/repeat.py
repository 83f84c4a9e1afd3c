"""``python -m tlsim.suite --repeat N``: is each case's outcome reproducible?

Runs the selection N times, each time with fresh worker processes, into ``OUT/repeat-1`` ..
``OUT/repeat-N`` (each resumable on its own), then compares each case's results with those of
the first run, timings aside (:func:`comparable`), and names the first field that differs, e.g.
``metrics.selector_accuracy: 0.931 (repeat 1) vs 0.933 (repeat 2)``. A case whose YAML gives an
``unreproducible:`` reason is listed with that reason and does not fail the check. Writes
``OUT/repeat.json`` and ``OUT/repeat.md``; exit status 1 if any other case differs.
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any, Optional

from tlsim.fsutil import atomic_write_text
from tlsim.suite.case import load_cases

#: Keys that vary run to run by nature (wall-clock time, where a log or retry went), at any depth.
VOLATILE = frozenset({"wall_s", "attempts", "log", "log_tail"})


def comparable(value: Any) -> Any:
    """``value`` without :data:`VOLATILE` keys, at any depth."""
    if isinstance(value, dict):
        return {k: comparable(v) for k, v in value.items() if k not in VOLATILE}
    if isinstance(value, list):
        return [comparable(v) for v in value]
    return value


def first_difference(a: Any, b: Any, path: str = "") -> Optional[tuple[str, Any, Any]]:
    """The first place where ``a`` and ``b`` differ, as ``(dotted path, a's value, b's value)``, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b), key=str):
            sub = f"{path}.{key}" if path else str(key)
            if key not in a or key not in b:
                return sub, a.get(key, "<missing>"), b.get(key, "<missing>")
            found = first_difference(a[key], b[key], sub)
            if found:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list):
        for i, (x, y) in enumerate(zip(a, b)):
            found = first_difference(x, y, f"{path}[{i}]")
            if found:
                return found
        if len(a) != len(b):
            return f"{path} (length)", len(a), len(b)
        return None
    return None if a == b else (path, a, b)


def _short(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, default=str)
    return text if len(text) <= 80 else text[:77] + "..."


def compare(runs: list[dict[str, dict]], reasons: dict[str, Optional[str]]) -> list[dict]:
    """One row per case: ``{"name", "reproducible", "field", "values", "repeat", "reason"}``."""
    rows = []
    for name in runs[0]:
        first = comparable(runs[0][name])
        row = {"name": name, "reproducible": True, "reason": reasons.get(name)}
        for k, run in enumerate(runs[1:], start=2):
            other = run.get(name)
            diff = ("(case)", "ran", "missing") if other is None else first_difference(first, comparable(other))
            if diff:
                row.update(reproducible=False, field=diff[0], values=[diff[1], diff[2]], repeat=k)
                break
        rows.append(row)
    return rows


def run_repeats(opts, times: int, say=print) -> list[dict]:
    """Run the suite ``times`` times (``OUT/repeat-K``) and :func:`compare` the results."""
    # lazy: the runner imports the backends; this module is imported by the CLI for --help too
    from tlsim.suite.runner import run_suite

    out = Path(opts.out)
    runs = []
    for k in range(1, times + 1):
        say(f"suite --repeat: run {k} of {times} into {out / f'repeat-{k}'}")
        outcome = run_suite(replace(opts, out=str(out / f"repeat-{k}"), update_baseline=False))
        runs.append({r["name"]: r for r in outcome.results})
    reasons = {c.name: c.spec.unreproducible for c in load_cases(opts.cases)}
    rows = compare(runs, reasons)
    atomic_write_text(out / "repeat.json", json.dumps({"times": times, "cases": rows}, indent=1) + "\n")
    atomic_write_text(out / "repeat.md", _markdown(rows, times))
    return rows


def _markdown(rows: list[dict], times: int) -> str:
    lines = [
        f"# Reproducibility: each case {times} times in fresh processes",
        "",
        "| case | reproducible | first differing field | values | documented reason |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        values = (
            "" if r["reproducible"] else f"{_short(r['values'][0])} (1) vs {_short(r['values'][1])} ({r['repeat']})"
        )
        lines.append(
            f"| {r['name']} | {'yes' if r['reproducible'] else 'no'} | {r.get('field', '')} | {values} | {r['reason'] or ''} |"
        )
    return "\n".join(lines) + "\n"


def main(opts, times: int) -> int:
    """The CLI's ``--repeat``: run, compare, print one line per differing case; 1 if any is undocumented."""
    rows = run_repeats(opts, times, say=lambda m: print(m, file=sys.stderr, flush=True))
    bad = [r for r in rows if not r["reproducible"] and not r["reason"]]
    for r in rows:
        if not r["reproducible"]:
            tag = "KNOWN-UNREPRODUCIBLE" if r["reason"] else "UNREPRODUCIBLE"
            a, b = (_short(v) for v in r["values"])
            print(f"{tag} {r['name']}: {r['field']}: {a} (repeat 1) vs {b} (repeat {r['repeat']})")
    same = sum(r["reproducible"] for r in rows)
    print(f"suite --repeat {times}: {same} of {len(rows)} cases reproducible; report {opts.out}/repeat.md")
    return 1 if bad else 0
