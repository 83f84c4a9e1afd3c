"""``report.html`` of a search: the margin against each parameter, the best trials, the failures."""

from __future__ import annotations

import html
import io
import math
from pathlib import Path

from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.search.trial import NO_EXPOSURE

_CSS = """body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse;margin-bottom:2em}
td,th{border:1px solid #ccc;padding:4px 6px;font-size:13px;vertical-align:top}th{background:#eee}
.viol{background:#f8d0d0}img.plot{max-width:420px;margin:4px}img.thumb{max-width:320px}code{font-size:12px}"""


def _scored(trials: list) -> list:
    return [t for t in trials if t.get("margin") is not None and t.get("status") != "error"]


def _plt():
    import matplotlib  # lazy: matplotlib costs 0.3 s or more to import; only the report draws

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: see above (and after the backend is chosen)

    return plt


def _save(fig, path: Path) -> None:
    plt = _plt()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def convergence_plot(trials: list, objective: str, path: Path) -> None:
    """Each trial's margin and the best so far, against the trial number."""
    fig, ax = _plt().subplots(figsize=(6, 3.2))
    xs, ys = [], []
    for t in _scored(trials):
        xs.append(t["number"])
        ys.append(t["margin"])
    best, run = [], math.inf
    for y in ys:
        run = min(run, y)
        best.append(run)
    ax.scatter(xs, ys, s=14, c=["#c22" if y < 0 else "#36c" for y in ys], label="trial")
    ax.step(xs, best, where="post", color="k", lw=1, label="best so far")
    ax.axhline(0.0, color="#c22", lw=0.8, ls="--")
    ax.set_xlabel("trial")
    ax.set_ylabel(objective)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    _save(fig, path)


def parameter_plot(trials: list, objective: str, param, path: Path) -> None:
    """The margin against one parameter's value (choices as categories)."""
    fig, ax = _plt().subplots(figsize=(4.2, 3.0))
    pts = [(t["values"].get(param.path), t["margin"]) for t in _scored(trials)]
    if param.kind == "choice":
        labels = [str(c) for c in param.choices]
        xs = [labels.index(str(v)) if str(v) in labels else -1 for v, _ in pts]
        ax.set_xticks(range(len(labels)), labels, rotation=30, fontsize=8)
    else:
        xs = [v for v, _ in pts]
    ys = [m for _, m in pts]
    ax.scatter(xs, ys, s=14, c=["#c22" if y < 0 else "#36c" for y in ys])
    ax.axhline(0.0, color="#c22", lw=0.8, ls="--")
    ax.set_xlabel(param.path)
    ax.set_ylabel(objective)
    fig.tight_layout()
    _save(fig, path)


def write_report(out: Path, opts, space, outcome, command: str) -> Path:
    """Write ``out/report.html`` and its plots under ``out/plots``; returns the report's path."""
    e = html.escape
    plots = out / "plots"
    convergence_plot(outcome.trials, space.objective, plots / "convergence.png")
    for i, p in enumerate(space.parameters):
        parameter_plot(outcome.trials, space.objective, p, plots / f"param_{i}.png")
    best = outcome.best
    n_viol = sum(bool(t.get("violation")) for t in outcome.trials)
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>tlsim search</title>",
        f"<style>{_CSS}</style></head><body><h1>tlsim search: {e(Path(opts.case).stem)}</h1>",
        f"<p><code>{e(command)}</code></p>",
        f"<p>objective <b>{e(space.objective)}</b> (minimised; below 0 is a violation) · {len(outcome.trials)} trials · "
        f"sampler {e(opts.sampler)} seed {opts.seed} · backend {e(opts.backend)} x {opts.workers} · "
        f"{n_viol} violating trials · first at trial {outcome.first_violation or '-'} · "
        f"best {e(str(best['margin'] if best else None))} (trial {best['number'] if best else '-'}) · "
        f"wall {outcome.wall_s:.0f} s</p>",
        "<h2>Margin against trial and parameters</h2><div>",
        "<img class='plot' src='plots/convergence.png' alt='convergence'>",
    ]
    parts += [f"<img class='plot' src='plots/param_{i}.png' alt='{e(p.path)}'>" for i, p in enumerate(space.parameters)]
    parts.append("</div><h2>Best trials</h2>")
    parts.append(_trials_table(outcome.trials, space))
    parts.append("<h2>Failures (reduced)</h2>")
    parts.append(_failures(out, outcome) if outcome.failures else "<p>none</p>")
    parts.append("</body></html>")
    path = out / "report.html"
    atomic_write_text(path, "\n".join(parts) + "\n")
    return path


def _trials_table(trials: list, space, n: int = 10) -> str:
    e = html.escape
    head = "".join(f"<th>{e(p.path)}</th>" for p in space.parameters)
    rows = []
    ranked = sorted(_scored(trials), key=lambda t: (t["margin"], t["number"]))[:n]
    for t in ranked:
        cells = "".join(f"<td>{e(_fmt(t['values'].get(p.path)))}</td>" for p in space.parameters)
        cls = " class='viol'" if t.get("violation") else ""
        events = ", ".join(f"{ev['kind']}@{ev['t_s']:.1f}s" for ev in t.get("events", []) if ev["kind"] != "hard_brake")
        rows.append(f"<tr{cls}><td>{t['number']}</td><td>{_fmt(t['margin'])}</td>{cells}<td>{e(events)}</td></tr>")
    unexposed = sum(1 for t in trials if t.get("objective") == NO_EXPOSURE)
    note = (
        f"<p><small>{unexposed} trials never met the objective's situation (no margin).</small></p>"
        if unexposed
        else ""
    )
    return f"<table><tr><th>trial</th><th>margin</th>{head}<th>events</th></tr>{''.join(rows)}</table>{note}"


def _failures(out: Path, outcome) -> str:
    e = html.escape
    by_number = {t["number"]: t for t in outcome.trials}
    parts = []
    for f in outcome.failures:
        t = by_number.get(f["trial"], {})
        arts = t.get("artifacts", {})
        thumb = arts.get("thumbnail")
        img = (
            f"<img class='thumb' src='trials/{e(thumb)}' alt='thumbnail'>"
            if thumb and (out / "trials" / thumb).is_file()
            else ""
        )
        prof = arts.get("profile")
        link = f"<a href='trials/{e(prof)}'>profile plot</a>" if prof and (out / "trials" / prof).is_file() else ""
        cases = f.get("cases") or []
        folder = Path(cases[-1]).parent if cases else out / "found"
        repro = f"python -m tlsim.suite --cases {folder} --filter name:{f['name']} --out out/found_check"
        vals = ", ".join(f"{k}={_fmt(v)}" for k, v in f["values"].items())
        shown = ", ".join(f"{k} {_fmt(v)}" for k, v in (f.get("violations") or {}).items())
        parts.append(
            f"<h3>{e(f['name'])}</h3><p>trial {f['trial']}, margin {_fmt(f['margin'])}; violations: {e(shown)}; "
            f"reduced values: {e(vals)}</p>"
            f"{img}<p>{link}</p><p>reproduce: <code>{e(repro)}</code></p>"
        )
    return "\n".join(parts)


def _fmt(v) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)
