"""Reports of a suite run: JUnit XML, ``report.md`` and a static ``report.html``, plus the matrix.

The matrix is the closed-loop counterpart of the ViTLR paper's Table II: agents x perception
(gt-boxes, vitlr1, vitlr3) rows, condition-group columns; each cell sums red violations (R), amber
violations (A), correct stops (S), false stops (F) and false-go frames (G) over the cases that ran in it.
The cases table gives each case's selector accuracy, overall (within 120 m of the stop line) and by
distance to the stop line (:data:`~tlsim.selector.stats.DISTANCE_BINS_M`).
All links in ``report.html`` are relative to the output folder and only name files that exist.
"""

from __future__ import annotations

import html
import re
import xml.etree.ElementTree as ET
from collections import defaultdict
from pathlib import Path

from tlsim.fsutil import atomic_write_text
from tlsim.selector.stats import DISTANCE_BIN_LABELS
from tlsim.suite.case import GROUPS

MATRIX_PERCEPTIONS = ("gt-boxes", "none", "vitlr1", "vitlr3")
CELL_KEYS = (
    ("red_violations", "R"),
    ("amber_violations", "A"),
    ("stopped_correctly", "S"),
    ("false_stops", "F"),
    ("false_go_frames", "G"),
)


def matrix(results: list[dict]) -> dict:
    """``{(agent, perception): {group: {"R","A","S","F","G","cases","skipped","errors","acc"}}}``.

    A case without metrics counts as ``errors`` (it could not be judged) or ``skipped`` (no model).

    ``acc`` lists the selector accuracies of the cell's cases that have one (none without
    perception); the cell shows their mean: where the counts tie, it separates recognizers.
    """
    cells: dict = defaultdict(
        lambda: defaultdict(
            lambda: {"R": 0, "A": 0, "S": 0, "F": 0, "G": 0, "cases": 0, "skipped": 0, "errors": 0, "acc": []}
        )
    )
    for r in results:
        cell = cells[(r.get("agent", "?"), r.get("perception", "?"))][r.get("group", "nominal")]
        if r["status"] == "skipped" or not r.get("metrics"):
            cell["errors" if r["status"] == "error" else "skipped"] += 1
            continue
        cell["cases"] += 1
        for key, short in CELL_KEYS:
            cell[short] += int(r["metrics"].get(key) or 0)
        acc = r["metrics"].get("selector_accuracy")
        if acc is not None:
            cell["acc"].append(float(acc))
    return cells


def _rows(cells: dict) -> list[tuple[str, str]]:
    order = {p: i for i, p in enumerate(MATRIX_PERCEPTIONS)}
    return sorted(cells, key=lambda k: (k[0], order.get(k[1], 99), k[1]))


def _cell_text(c: dict | None) -> str:
    if not c:
        return "-"
    extra = (f" +{c['errors']} error" if c["errors"] else "") + (f" +{c['skipped']} skipped" if c["skipped"] else "")
    if c["cases"] == 0:
        return extra.strip(" +")
    text = " ".join(f"{s}{c[s]}" for _, s in CELL_KEYS) + f" /{c['cases']}"
    if c["acc"]:
        text += f" sel {sum(c['acc']) / len(c['acc']):.2f}"
    return text + extra


def write_junit(path: Path, results: list[dict]) -> None:
    suite = ET.Element(
        "testsuite",
        name="tlsim.regression",
        tests=str(len(results)),
        failures=str(sum(r["status"] == "fail" for r in results)),
        errors=str(sum(r["status"] == "error" for r in results)),
        skipped=str(sum(r["status"] == "skipped" for r in results)),
        time=f"{sum(r.get('wall_s', 0.0) for r in results):.3f}",
    )
    for r in results:
        tc = ET.SubElement(
            suite,
            "testcase",
            classname=f"tlsim.regression.{r.get('group', 'nominal')}",
            name=r["name"],
            time=f"{r.get('wall_s', 0.0):.3f}",
        )
        msg = "; ".join(r.get("reasons", []))
        if r["status"] == "fail":
            ET.SubElement(tc, "failure", message=msg).text = msg
        elif r["status"] == "error":
            ET.SubElement(tc, "error", message=msg).text = msg
        elif r["status"] == "skipped":
            ET.SubElement(tc, "skipped", message=msg)
        elif r["status"] == "flaky":  # passed on a retry: a pass in JUnit's terms, marked and explained
            props = ET.SubElement(tc, "properties")
            ET.SubElement(props, "property", name="flaky", value="true")
            ET.SubElement(tc, "system-err").text = msg
        cause = r.get("cause")
        if r["status"] == "error" and cause and cause.get("log_tail"):
            ET.SubElement(tc, "system-err").text = "\n".join(cause["log_tail"])
    ET.indent(suite)
    atomic_write_text(path, ET.tostring(suite, encoding="unicode", xml_declaration=True) + "\n")


def _metric(r: dict, key: str) -> str:
    m = r.get("metrics") or {}
    v = m.get(key)
    if v is None:
        return "-"
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def _red_margin(r: dict) -> str:
    """The case's red margin [m] (:mod:`tlsim.judge.margins`; below 0 a red violation), or "-"."""
    v = ((r.get("metrics") or {}).get("margins") or {}).get("red_margin_m")
    return "-" if v is None else f"{v:.2f}"


#: Header of the by-distance column: the bins' labels, one accuracy each in :func:`_by_distance`.
BY_DISTANCE_HEADER = f"selector acc. by distance ({'/'.join(DISTANCE_BIN_LABELS)} m)"


def _by_distance(r: dict) -> str:
    """``"0.99/0.97/0.80/-"``: the case's selector accuracy per distance bin ("-": empty bin, or a result without them)."""
    accs = (r.get("metrics") or {}).get("selector_accuracy_by_distance") or {}
    if not any(accs.get(label) is not None for label in DISTANCE_BIN_LABELS):
        return "-"
    return "/".join("-" if accs.get(label) is None else f"{accs[label]:.2f}" for label in DISTANCE_BIN_LABELS)


def _events(r: dict) -> list[str]:
    return [
        f"{e['kind']}@{e['t_s']:.1f}s" + (f" {e['state']}" if e.get("state") else "")
        for e in r.get("events", [])
        if e["kind"] != "hard_brake"
    ]


def write_markdown(path: Path, results: list[dict], regressions: list[str], meta: dict) -> None:
    lines = [
        "# tlsim regression suite",
        "",
        f"{meta['counts']}  ·  wall {meta['wall_s']:.0f} s  ·  backend {meta['backend']}  ·  baseline {meta['baseline'] or 'none'}",
        "",
    ]
    lines += ["## Regressions", ""] + ([f"- {r}" for r in regressions] or ["none"]) + [""]
    lines += meta.get("planner", [])
    lines += [
        "## Matrix (R red violations, A amber violations, S correct stops, F false stops, /n cases, sel mean selector accuracy)",
        "",
    ]
    cells = matrix(results)
    lines.append("| agent | perception | " + " | ".join(GROUPS) + " |")
    lines.append("|---|---|" + "---|" * len(GROUPS))
    for key in _rows(cells):
        lines.append(f"| {key[0]} | {key[1]} | " + " | ".join(_cell_text(cells[key].get(g)) for g in GROUPS) + " |")
    lines += [
        "",
        "## Cases",
        "",
        "| case | status | score | red | red margin m | amber | stops | false stops | false-go frames | selector acc. | "
        f"{BY_DISTANCE_HEADER} | events | why |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        why = "; ".join(r.get("reasons", [])).replace("|", "/")
        lines.append(
            f"| {r['name']} | {r['status']} | {_metric(r, 'score')} | {_metric(r, 'red_violations')} | {_red_margin(r)} | "
            f"{_metric(r, 'amber_violations')} | {_metric(r, 'stopped_correctly')} | {_metric(r, 'false_stops')} | "
            f"{_metric(r, 'false_go_frames')} | {_metric(r, 'selector_accuracy')} | {_by_distance(r)} | "
            f"{', '.join(_events(r))} | {why} |"
        )
    atomic_write_text(path, "\n".join(lines) + "\n")


_CSS = """body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse;margin-bottom:2em}
td,th{border:1px solid #ccc;padding:4px 6px;font-size:13px;vertical-align:top}th{background:#eee}
.pass{background:#d8f5d8}.fail{background:#f8d0d0}.error{background:#f0c0f0}.flaky{background:#fbe7b0}.skipped{background:#eee;color:#666}
.reg{color:#b00;font-weight:bold}img.thumb{max-width:240px;max-height:150px;display:block}small{color:#555}"""


def write_html(path: Path, out: Path, results: list[dict], regressions: list[str], meta: dict) -> None:
    e = html.escape
    cells = matrix(results)
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>tlsim regression suite</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>tlsim regression suite</h1>",
        f"<p>{e(meta['counts'])} · wall {meta['wall_s']:.0f} s · backend {e(meta['backend'])} · baseline {e(str(meta['baseline'] or 'none'))}</p>",
        "<h2>Regressions</h2>",
    ]
    parts.append(
        "<ul>" + "".join(f"<li class='reg'>{e(r)}</li>" for r in regressions) + "</ul>"
        if regressions
        else "<p>none</p>"
    )
    parts.append(meta.get("planner_html", ""))
    parts.append(
        "<h2>Matrix</h2><p><small>R red violations, A amber violations, S correct stops, F false stops, /n cases run, sel mean selector accuracy</small></p>"
    )
    parts.append("<table><tr><th>agent</th><th>perception</th>" + "".join(f"<th>{g}</th>" for g in GROUPS) + "</tr>")
    for key in _rows(cells):
        parts.append(
            f"<tr><td>{e(key[0])}</td><td>{e(key[1])}</td>"
            + "".join(f"<td>{e(_cell_text(cells[key].get(g)))}</td>" for g in GROUPS)
            + "</tr>"
        )
    parts.append(
        "</table><h2>Cases</h2><table><tr><th>thumbnail</th><th>case</th><th>outcome</th><th>score</th><th>R</th><th>A</th>"
        f"<th>S</th><th>F</th><th>G</th><th>selector accuracy</th><th>{html.escape(BY_DISTANCE_HEADER)}</th>"
        "<th>events</th><th>evidence</th></tr>"
    )
    for r in results:
        arts = r.get("artifacts", {})

        def link(key: str, arts=arts) -> str | None:
            rel = arts.get(key)
            return rel if rel and (out / rel).is_file() else None

        thumb = link("thumbnail")
        img = f"<img class='thumb' src='{e(thumb)}' alt='{e(r['name'])}'>" if thumb else ""
        ev = []
        if r["status"] in ("fail", "error", "flaky"):
            for key, label in (("video", "video"), ("profile", "profile plot")):
                if link(key):
                    ev.append(f"<a href='{e(link(key))}'>{label}</a>")
            log = f"logs/{r['name']}.log"
            if r["status"] != "fail" and (out / log).is_file():
                ev.append(f"<a href='{e(log)}'>log</a>")
        elif link("profile"):
            ev.append(f"<a href='{e(link('profile'))}'>profile plot</a>")
        checks = "".join(
            f"<br><small>{'✓' if c['ok'] else '✗'} {e(k)}: {e(c['detail'])}</small>"
            for k, c in r.get("checks", {}).items()
        )
        reasons = "".join(f"<br><small>{e(x)}</small>" for x in r.get("reasons", []))
        reasons += "".join(f"<br><small>note: {e(x)}</small>" for x in r.get("notes", []))
        reasons += "".join(
            f"<br><small>attempt {i + 1}: {e(a.get('status', ''))}, {e('; '.join(a.get('reasons', [])[:1]))}</small>"
            for i, a in enumerate(r.get("attempts", []))
        )
        parts.append(
            f"<tr class='{e(r['status'])}'><td>{img}</td><td><b>{e(r['name'])}</b><br><small>{e(r.get('description', ''))}</small>"
            f"<br><small>{e(str(r.get('scene')))} · {e(str(r.get('agent')))} · {e(str(r.get('perception')))}"
            f"{' / ' + e(str(r['backend'])) if r.get('backend') else ''} · seed {r.get('seed')} · {e(str(r.get('group')))}</small></td>"
            f"<td>{e(r['status'])}{reasons}{checks}</td><td>{_metric(r, 'score')}</td><td>{_metric(r, 'red_violations')}</td>"
            f"<td>{_metric(r, 'amber_violations')}</td><td>{_metric(r, 'stopped_correctly')}</td><td>{_metric(r, 'false_stops')}</td>"
            f"<td>{_metric(r, 'false_go_frames')}</td><td>{_metric(r, 'selector_accuracy')}</td><td>{e(_by_distance(r))}</td>"
            f"<td><small>{e(', '.join(_events(r)))}</small></td><td>{' '.join(ev)}</td></tr>"
        )
    parts.append("</table></body></html>")
    atomic_write_text(path, "\n".join(parts) + "\n")


def broken_links(report: Path) -> list[str]:
    """Relative ``src``/``href`` targets of ``report`` that do not exist (for tests and a final self-check)."""
    text = report.read_text()
    out = []
    for target in re.findall(r"(?:src|href)='([^']+)'", text):
        if "://" in target or target.startswith("#"):
            continue
        if not (report.parent / html.unescape(target)).is_file():
            out.append(target)
    return out
