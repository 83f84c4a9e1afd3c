"""The planner test kit: the catalogue's cases with your planner in place of ``stop_line``.

``python -m tlsim.suite --agent path/to/my_planner.py`` runs every case written for the reference
planner (``agent: stop_line``) with the given agent file instead. Cases that exist to make a
particular agent fail or succeed (the signal-blind ``ignore_lights``, the ``oracle``) are left out
unless ``--all-agent-cases`` asks for them. In this mode a case passes when the planner runs no red
light and has no collision; the case's own ``expect`` (written for ``stop_line``) and its
``exercises`` checks are reported as notes, since another planner may reach the line in another
phase. The report sets the planner's figures beside the baseline's ``stop_line`` figures.
"""

from __future__ import annotations

import hashlib
import html
from dataclasses import replace
from pathlib import Path
from typing import Optional

from tlsim.errors import ConfigError
from tlsim.suite.case import Case, check_expectation

#: The reference planner whose cases the kit takes.
REFERENCE_AGENT = "stop_line"
#: What a planner must meet on every case.
PLANNER_EXPECT = {"red_violations": 0, "collisions": 0}
#: Figures set side by side (planner, then the baseline's stop_line where it recorded them).
COMPARED = (
    "red_violations",
    "collisions",
    "amber_violations",
    "stopped_correctly",
    "false_stops",
    "hard_brakes",
    "score",
)

AGENTS_DIR = Path(__file__).resolve().parents[2] / "agents"


def resolve_agent(text: str) -> Path:
    """The agent file ``text`` names: a path to a ``.py`` file, or ``NAME`` for ``agents/NAME.py``.

    Raises:
        ConfigError: no such file.
    """
    path = Path(text)
    if not text.endswith(".py"):
        path = AGENTS_DIR / f"{text}.py"
    if not path.is_file():
        raise ConfigError(
            f"--agent {text}: no agent file {path}",
            "pass a .py file that defines make_agent(**kwargs), or a name from agents/",
        )
    return path.resolve()


def select_cases(cases: list[Case], include_all: bool) -> list[Case]:
    """The cases a planner runs: those written for ``stop_line``, or every case with ``include_all``."""
    return list(cases) if include_all else [c for c in cases if c.spec.agent == REFERENCE_AGENT]


def with_agent(case: Case, agent) -> Case:
    """``case`` driven by ``agent`` (an agent file's :class:`Path`, or an agent object) with the
    planner's expectations; its digest covers the agent file.

    Resume keys results by digest, so a result of another planner (or of an edited file) is redone.
    """
    if isinstance(agent, Path):
        label, content = str(agent), agent.read_bytes()
    else:
        label = str(getattr(agent, "name", None) or type(agent).__name__)
        content = f"{type(agent).__module__}.{type(agent).__qualname__}".encode()
    digest = hashlib.sha256(f"{case.digest}:planner:".encode() + content).hexdigest()[:16]
    spec = replace(case.spec, agent=label, agent_args={}, expect=dict(PLANNER_EXPECT))
    return replace(case, spec=spec, digest=digest)


def planner_notes(reference_expect: dict, metrics: dict, checks: dict) -> list[str]:
    """What the case asked of ``stop_line`` that this planner's episode did not show (information only)."""
    notes = [
        f"stop_line's expectation {k} {v} not met: {metrics.get(k)}"
        for k, v in reference_expect.items()
        if k in metrics and not check_expectation(metrics[k], v)
    ]
    notes += [f"scenario not exercised: {k}: {c['detail']}" for k, c in checks.items() if not c["ok"]]
    return notes


def unsafe(result: dict) -> Optional[str]:
    """Why ``result`` makes the kit exit non-zero (a red violation, a collision, an error), or ``None``."""
    if result["status"] == "error":
        return f"{result['name']}: error ({'; '.join(result.get('reasons', []))[:200]})"
    m = result.get("metrics") or {}
    bad = [f"{k} {m[k]}" for k in ("red_violations", "collisions") if m.get(k)]
    return f"{result['name']}: {', '.join(bad)}" if bad else None


def comparison(results: list[dict], baseline: dict) -> list[dict]:
    """Per case, each of :data:`COMPARED` as ``(planner, stop_line)``; ``None`` where not recorded."""
    rows = []
    for r in results:
        m = r.get("metrics") or {}
        base = baseline.get(r["name"]) or {}
        rows.append(
            {
                "name": r["name"],
                "status": r["status"],
                "figures": {k: (m.get(k), base.get(k)) for k in COMPARED},
                "reference_status": base.get("status"),
            }
        )
    return rows


def _fmt(v) -> str:
    return "-" if v is None else (f"{v:.3f}" if isinstance(v, float) else str(v))


def comparison_html(rows: list[dict], agent: str) -> str:
    """The side-by-side table for ``report.html``."""
    e = html.escape
    head = "".join(f"<th>{e(k.replace('_', ' '))}</th>" for k in COMPARED)
    body = "".join(
        f"<tr class='{e(row['status'])}'><td>{e(row['name'])}</td><td>{e(row['status'])}</td>"
        + "".join(f"<td>{_fmt(row['figures'][k][0])} / {_fmt(row['figures'][k][1])}</td>" for k in COMPARED)
        + "</tr>"
        for row in rows
    )
    return (
        f"<h2>Planner {e(agent)} against stop_line</h2><p><small>each cell: planner / stop_line's baseline</small></p>"
        f"<table><tr><th>case</th><th>status</th>{head}</tr>{body}</table>"
    )


def comparison_markdown(rows: list[dict], agent: str) -> list[str]:
    """The side-by-side table for ``report.md``: ``planner / stop_line`` in each cell."""

    def cell(pair) -> str:
        return f"{_fmt(pair[0])} / {_fmt(pair[1])}"

    head = " | ".join(k.replace("_", " ") for k in COMPARED)
    lines = [
        f"## Planner {agent} against stop_line (each cell: planner / stop_line's baseline)",
        "",
        f"| case | status | {head} |",
        "|---|---|" + "---|" * len(COMPARED),
    ]
    for row in rows:
        cells = " | ".join(cell(row["figures"][k]) for k in COMPARED)
        lines.append(f"| {row['name']} | {row['status']} | {cells} |")
    return lines + [""]
