"""The evaluation's outputs: the JSON of one model, markdown tables, the Fig. 5-7 style plots and
the per-light CSV.

Figures are percent in the tables and plots, fractions in the JSON. Error causes are those of
:mod:`tlsim.vitlr.analysis`.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.vitlr.analysis import FP_CAUSES, GT_CAUSES, LIGHT_COLUMNS, light_rows


def light_table(clips, records, res: dict, cfg) -> list[dict]:
    """Rows of :func:`tlsim.vitlr.analysis.light_rows` at the result's best-F1 threshold, each
    led by its ``clip`` id and ``frame`` index (records numbered from 0, clip by clip, as
    :func:`tlsim.vitlr.evaluate.image_records` makes them)."""
    where = [(c.clip_id, t) for c in clips for t in range(len(c.frames))]
    thr = res["score_threshold"] if res["score_threshold"] is not None else 1.0
    rows = light_rows(records, cfg.num_states, cfg.states, thr)
    for r in rows:
        r["clip"], r["frame"] = where[r["image_id"]]
    return rows


def write_lights_csv(path: Path, rows: list[dict]) -> None:
    """``rows`` of :func:`light_table` as CSV (atomic write)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["clip", "frame", *LIGHT_COLUMNS], lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, buf.getvalue())


def _summary(res: dict) -> dict:
    keys = ("map50", "precision", "recall", "f1", "n_gt", "n_images")
    return {k: res.get(k) for k in keys}


def to_json(res: dict, name: str, split: str, fps: dict | None) -> dict:
    """The evaluation JSON of one model (see module doc)."""
    out = {
        "model": name,
        "split": split,
        "map50": res["map50"],
        "precision": res["precision"],
        "recall": res["recall"],
        "f1": res["f1"],
        "score_threshold": res["score_threshold"],
        "ap": res["ap"],
        "by_distance": {k: _summary(v) for k, v in res["by_distance"].items()},
        "by_range": {k: _summary(v) for k, v in res["by_range"].items()},
        "by_reach": {k: _summary(v) for k, v in res["by_reach"].items()},
        "by_scenario": {k: _summary(v) for k, v in res["by_scenario"].items()},
        "by_condition": {k: _summary(v) for k, v in res["by_condition"].items()},
        "n_frames": res["n_frames"],
        "n_images": res["n_images"],
        "n_gt": res["n_gt"],
        "nms_iou": res.get("nms_iou", 0.0),
    }
    if "errors" in res:
        out["errors"] = res["errors"]
    if fps is not None:
        out["fps"] = fps
    return out


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.2f}"


def markdown(results: dict[str, dict]) -> str:
    """Markdown tables (percent) for one or more models' evaluation JSONs."""
    lines = [
        "| model | frames | mAP@0.5 | precision | recall | F1 | FPS (torch, full / streaming) | images |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for name, r in results.items():
        fps = r.get("fps")
        f = f"{fps['torch_full']:.1f} / {fps['torch_streaming']:.1f}" if fps else "-"
        lines.append(
            f"| {name} | {r['n_frames']} | {_pct(r['map50'])} | {_pct(r['precision'])} | {_pct(r['recall'])} "
            f"| {_pct(r['f1'])} | {f} | {r['n_images']} |"
        )
    for title, key in (
        ("Target distance [m]", "by_distance"),
        ("Range [m]", "by_range"),
        ("Reach [m]", "by_reach"),
        ("Complex scenarios", "by_scenario"),
        ("Conditions", "by_condition"),
    ):
        if not all(key in r for r in results.values()):  # JSONs written before the group existed
            continue
        groups = list(next(iter(results.values()))[key])
        lines += [
            "",
            f"**{title}** (mAP@0.5 / F1, %; lights in the subset)",
            "",
            "| model | " + " | ".join(groups) + " |",
            "| --- |" + " --- |" * len(groups),
        ]
        for name, r in results.items():
            cells = [f"{_pct(r[key][g]['map50'])} / {_pct(r[key][g]['f1'])} ({r[key][g]['n_gt']})" for g in groups]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += error_tables(results)
    ap_names = list(next(iter(results.values()))["ap"])
    lines += [
        "",
        "**AP per state** (%)",
        "",
        "| model | " + " | ".join(ap_names) + " |",
        "| --- |" + " --- |" * len(ap_names),
    ]
    for name, r in results.items():
        lines.append(f"| {name} | " + " | ".join(_pct(r["ap"][s]) for s in ap_names) + " |")
    return "\n".join(lines) + "\n"


def error_tables(results: dict[str, dict]) -> list[str]:
    """Markdown lines: the causes of misses and false positives (:mod:`tlsim.vitlr.analysis`)
    per model, overall and per distance bin, then each model's state confusion."""
    with_errors = {n: r["errors"] for n, r in results.items() if r.get("errors")}
    if not with_errors:
        return []
    lines = [
        "",
        "**Errors at the best-F1 threshold** (lights: correct / wrong state / right state under the threshold / badly boxed / missed; "
        "false positives: duplicate / wrong state / badly boxed / background)",
        "",
        "| model | subset | threshold | lights | "
        + " | ".join(GT_CAUSES)
        + " | false pos. | "
        + " | ".join(FP_CAUSES)
        + " |",
        "| --- |" + " --- |" * (4 + len(GT_CAUSES) + len(FP_CAUSES)),
    ]
    for name, e in with_errors.items():
        subsets = [("all", e["all"])] + [(k, v) for g in ("by_distance", "by_range") for k, v in e.get(g, {}).items()]
        for sub, c in subsets:
            lines.append(
                f"| {name} | {sub} | {e['threshold']:.3f} | {c['n_gt']} | "
                + " | ".join(str(c["gt"][k]) for k in GT_CAUSES)
                + f" | {c['n_fp']} | "
                + " | ".join(str(c["fp"][k]) for k in FP_CAUSES)
                + " |"
            )
    for name, e in with_errors.items():
        table = e["all"].get("confusion")
        if not table:
            continue
        states = list(table)
        lines += [
            "",
            f"**State confusion, {name}** (rows: true state; columns: the state of the best detection at IoU >= 0.5)",
            "",
            "| true \\ predicted | " + " | ".join(states) + " |",
            "| --- |" + " --- |" * len(states),
        ]
        lines += [f"| {t} | " + " | ".join(str(table[t][p]) for p in states) + " |" for t in states]
    return lines


_METRICS = (("map50", "mAP"), ("precision", "Precision"), ("recall", "Recall"), ("f1", "F1"))


def plot_groups(results: dict[str, dict], key: str, title: str, path: Path) -> None:
    """Grouped bars (one panel per metric, groups = subsets, bars = models), like Figs 6-7."""
    import matplotlib  # lazy: matplotlib takes about 1 s to import and only the report plots need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: as above; after use("Agg"), so no display is needed

    groups = list(next(iter(results.values()))[key])
    fig, axes = plt.subplots(1, 4, figsize=(14, 3.2), sharey=True)
    width = 0.8 / max(1, len(results))
    for ax, (m, label) in zip(axes, _METRICS):
        for j, (name, r) in enumerate(results.items()):
            vals = [100 * (r[key][g][m] or 0.0) for g in groups]
            ax.bar(np.arange(len(groups)) + (j - (len(results) - 1) / 2) * width, vals, width, label=name)
        ax.set_xticks(np.arange(len(groups)), groups, rotation=20)
        ax.set_title(label)
        ax.set_ylim(0, 100)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("%")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="upper right", ncol=len(results), frameon=False)
    fig.suptitle(title, x=0.02, ha="left")
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    _save_fig(fig, path)
    plt.close(fig)


def plot_frames_sweep(results: dict[str, dict], path: Path) -> None:
    """Metrics against the number of input frames (the paper's Fig. 5)."""
    import matplotlib  # lazy: matplotlib takes about 1 s to import and only the report plots need it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: as above; after use("Agg"), so no display is needed

    rows = sorted(results.values(), key=lambda r: r["n_frames"])
    n = [r["n_frames"] for r in rows]
    fig, ax = plt.subplots(figsize=(5, 3.2))
    for m, label in _METRICS:
        ax.plot(n, [100 * (r[m] or 0.0) for r in rows], marker="o", label=label)
    ax.set_xlabel("consecutive frames n")
    ax.set_ylabel("%")
    ax.set_xticks(sorted(set(n)))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Temporal stability (frames sweep)")
    fig.tight_layout()
    _save_fig(fig, path)
    plt.close(fig)


def _save_fig(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    atomic_write_bytes(path, buf.getvalue())


def write_report(results: dict[str, dict], json_path: Path) -> list[Path]:
    """Markdown and the three figures next to ``json_path``; returns the files written."""
    stem = json_path.with_suffix("")
    md = stem.with_suffix(".md")
    atomic_write_text(md, markdown(results))
    files = [md]
    for key, title, suffix in (
        ("by_distance", "Performance by target distance [m]", "_fig6_distance.png"),
        ("by_scenario", "Performance in complex scenarios", "_fig7_scenario.png"),
    ):
        p = Path(f"{stem}{suffix}")
        plot_groups(results, key, title, p)
        files.append(p)
    p = Path(f"{stem}_fig5_frames.png")
    plot_frames_sweep(results, p)
    files.append(p)
    return files
