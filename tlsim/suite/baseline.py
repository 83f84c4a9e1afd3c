"""The committed baseline and the regression rule.

``baseline.json`` maps each case name to ``{"status", "red_violations", "amber_violations"}``,
plus, for reading the baseline on its own (the matrix, the claims in the README), the case's
``agent``, ``perception``, ``backend`` and ``group`` and its ``stopped_correctly``,
``false_stops``, ``selector_accuracy``, ``false_go_frames`` and ``green_start_delay_median_s``.
A regression is a case that passed in the baseline and now fails or errors, or whose red or amber
violation count went up (except where the case passes and its ``expect`` asks for at least that
many violations, as the signal-blind reference agents do: more of them is no regression). A
``flaky`` case (it passed only on a retry) is a regression unless the baseline already says
``flaky``, whether or not the baseline has the case. Otherwise a case missing from the baseline is
new, not a regression; a skipped case (model not available) is no regression either.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

from tlsim.errors import ConfigError
from tlsim.fsutil import atomic_write_text

COUNTS = ("red_violations", "amber_violations")


def load_baseline(path: Optional[str | Path]) -> dict:
    """The baseline's cases, or ``{}`` when ``path`` is None or missing."""
    if path is None or not Path(path).is_file():
        return {}
    try:
        data = json.loads(Path(path).read_text())
    except json.JSONDecodeError as err:
        raise ConfigError(
            f"{path}: malformed JSON ({err.msg} at line {err.lineno})", "fix it, or rewrite it with --update-baseline"
        ) from None
    if not isinstance(data, dict) or not isinstance(data.get("cases"), dict):
        raise ConfigError(f"{path}: no 'cases' mapping", "rewrite it with --update-baseline")
    return data["cases"]


#: Kept for the record and the matrix; the regression rule reads only ``status`` and ``COUNTS``.
RECORDED = ("stopped_correctly", "false_stops", "selector_accuracy", "false_go_frames", "green_start_delay_median_s")
CASE_KEYS = ("agent", "perception", "backend", "group")


def entry(result: dict) -> dict:
    """What the baseline keeps of one result."""
    m = result.get("metrics") or {}
    return {
        "status": result["status"],
        **{k: m.get(k) for k in COUNTS + RECORDED},
        **{k: result.get(k) for k in CASE_KEYS},
    }


def write_baseline(path: str | Path, results: list[dict], previous: dict) -> None:
    """Write the baseline: previous entries, updated with these results (cases not run are kept)."""
    cases = dict(previous)
    for r in results:
        cases[r["name"]] = entry(r)
    text = json.dumps(
        {
            "about": "tlsim regression baseline: python -m tlsim.suite --update-baseline",
            "cases": dict(sorted(cases.items())),
        },
        indent=1,
    )
    atomic_write_text(path, text + "\n")


def regressions(results: list[dict], baseline: dict) -> list[str]:
    """One line per regression, e.g. ``REGRESSION cross4_red_arrival: passed in baseline, now fail (...)``."""
    lines = []
    for r in results:
        base = baseline.get(r["name"])
        if r["status"] == "flaky" and (base or {}).get("status") != "flaky":
            why = "; ".join(r.get("reasons", [])[:1])
            lines.append(f"REGRESSION {r['name']}: flaky, {why}")
            continue
        if base is None or r["status"] == "skipped":
            continue
        if base.get("status") == "pass" and r["status"] in ("fail", "error"):
            why = "; ".join(r.get("reasons", [])[:3])
            lines.append(f"REGRESSION {r['name']}: passed in baseline, now {r['status']} ({why})")
            continue
        m = r.get("metrics") or {}
        for key in COUNTS:
            was, now = base.get(key), m.get(key)
            wanted = str((r.get("expect") or {}).get(key, "")).strip().startswith(">")
            if wanted and r["status"] == "pass":
                continue
            if was is not None and now is not None and now > was:
                lines.append(f"REGRESSION {r['name']}: {key} {was} -> {now}")
    return lines
