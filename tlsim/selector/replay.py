"""Re-run the arbiter with other settings on recorded readings: the false-go / green-delay trade-off.

``python -m tlsim.bench falsego`` stores, per episode, the arbiter's inputs frame by frame
(``arbiter_inputs``: time, raw state, confidence, head distance, crowding, group) and the truth
(``trace``). :func:`replay` feeds those inputs to a :class:`TemporalArbiter` with any
:class:`ArbiterConfig` and scores its output against the truth with
:class:`~tlsim.selector.falsego.GoStats`.

This is open loop: the ego's trajectory, and so the readings, are those of the recorded run. A
setting that would have made the car move differently would also have seen other frames. The
curve ranks settings; the closed-loop sweep with the chosen default is the evidence.

``python -m tlsim.selector.replay EPISODES_DIR... [--json PATH] [--plot PATH]`` prints the curve
over a grid of ``go_frames`` and ``distance_scale_m``.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
from dataclasses import replace
from pathlib import Path
from typing import Iterable, Optional, Sequence

import numpy as np

from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.selector.arbiter import ArbiterConfig, TemporalArbiter
from tlsim.selector.falsego import GoStats
from tlsim.signals import SignalState

#: Frames with the stop line farther than this are not scored (as in the closed loop) [m].
SCORED_RANGE_M = 120.0


def replay(
    episode: dict, config: ArbiterConfig, programs: dict, calibration=None, yellow_times: Optional[dict] = None
) -> dict:
    """GoStats summary of ``config`` on one recorded episode.

    Args:
        programs: group id -> legal transitions.
        yellow_times: group id -> programmed yellow time [s] (``SignalGroup.yellow_s``).
        calibration: a :class:`~tlsim.vitlr.calibration.StateCalibration` applied to the recorded
            scores (recordings made with raw scores), or ``None`` to use them as recorded.
    """
    truth = {row[0]: row for row in episode["trace"]}
    lines = _line_numbers(episode["trace"])
    arb = TemporalArbiter(config)
    stats = GoStats()
    for row_in in episode["arbiter_inputs"]:
        t, raw, score, dist, crowd = row_in[:5]
        # Recordings made before the group was traced: the line's number stands in for it.
        group = row_in[5] if len(row_in) > 5 else lines.get(t)
        if calibration is not None and raw in ("RED", "YELLOW", "GREEN"):
            score = calibration(score, raw.lower())
        state = None if raw is None else SignalState[raw]
        shown = arb.update(state, score, t, dist, crowd, programs.get(group), group, (yellow_times or {}).get(group))
        row = truth.get(t)
        if row is None or row[1] is None or row[3] is None or row[3] > SCORED_RANGE_M:
            known = row is not None and row[1] is not None
            stats.gap(t, SignalState[row[1]] if known else None)
            continue
        stats.update(t, SignalState[row[1]], shown, row[3], None, group)
    return stats.summary()


def _line_numbers(trace: list) -> dict:
    """Time -> the number of the stop line ahead (a new one wherever the distance jumps up by > 10 m)."""
    out, n, prev = {}, 0, None
    for t, _, _, d in trace:
        if d is not None and prev is not None and d > prev + 10.0:
            n += 1
        if d is not None:
            prev = d
        out[t] = f"line{n}"
    return out


def curve(
    episodes: Sequence[dict], configs: Iterable[tuple[str, ArbiterConfig]], signals: "SceneSignals", calibration=None
) -> list[dict]:
    """One point per config: false-go frames and episodes, green-start delay median and p90 [s]."""
    points = []
    for name, cfg in configs:
        frames, eps, delays, missed = 0, 0, [], 0
        for ep in episodes:
            scene = ep["scene"]
            s = replay(ep, cfg, signals.programs(scene), calibration, signals.yellow_times(scene))
            frames += s["false_go_frames"]
            eps += bool(s["false_go_frames"])
            delays += s["green_start_delays_s"]
            missed += s["green_onsets_missed"]
        points.append(
            {
                "setting": name,
                "false_go_frames": frames,
                "false_go_episodes": eps,
                "green_start_delay_median_s": round(float(np.median(delays)), 3) if delays else None,
                "green_start_delay_p90_s": round(float(np.percentile(delays, 90)), 3) if delays else None,
                "green_onsets": len(delays) + missed,
                "green_onsets_missed": missed,
                "episodes": len(episodes),
            }
        )
    return points


#: The curve's families: what each adds to the one before.
FAMILIES = {
    "confirm only": {"distance_scale_m": 1e9, "crowd_weight": 0.0, "illegal_frames": None},
    "+ program": {"distance_scale_m": 1e9, "crowd_weight": 0.0},
    "+ program, distance, crowding": {},
}


def grid(base: ArbiterConfig = ArbiterConfig(), go_frames=(1.0, 2.0, 4.0, 6.0, 8.0, 10.0)) -> list:
    """The settings of the README's curve: ``go_frames`` in each of :data:`FAMILIES`.

    ``confirm only`` is arbitration without the program (an illegal change needs what a legal
    one does), flat with distance and crowding; ``+ program`` holds illegal changes; the last is
    the full rule.
    """
    out = []
    for family, over in FAMILIES.items():
        for go in go_frames:
            kw = dict(over)
            if "illegal_frames" in kw:
                kw["illegal_frames"] = go
            out.append((f"{family}: go_frames={go:g}", replace(base, go_frames=go, **kw)))
    return out


class SceneSignals:
    """Each scene's signal groups' legal transitions and yellow times, built once per scene."""

    def __init__(self) -> None:
        self._cache: dict = {}

    def _maps(self, scene: str) -> tuple[dict, dict]:
        if scene not in self._cache:
            from tlsim.hdmap import HDMap  # lazy: sumolib reads the net
            from tlsim.scenes import load_scene  # lazy: with the map

            m = HDMap.from_scene(load_scene(scene))
            self._cache[scene] = (
                {gid: g.transitions for gid, g in m.groups.items() if g.transitions},
                {gid: g.yellow_s for gid, g in m.groups.items() if g.yellow_s},
            )
        return self._cache[scene]

    def programs(self, scene: str) -> dict:
        """Group id -> legal ``(from, to)`` changes."""
        return self._maps(scene)[0]

    def yellow_times(self, scene: str) -> dict:
        """Group id -> programmed yellow time [s]."""
        return self._maps(scene)[1]


def plot_curve(points: list[dict], path: Path, default: Optional[str] = None, marks: Sequence = ()) -> None:
    """The curve as a PNG; ``marks``: extra ``(label, median delay [s], false-go frames)`` points."""
    import matplotlib  # lazy: plotting only here

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: with matplotlib

    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=110)
    series: dict = {}
    for p in points:
        if p["green_start_delay_median_s"] is None or ": go_frames=" not in p["setting"]:
            continue
        series.setdefault(p["setting"].split(": ")[0], []).append(p)
    for family, pts in series.items():
        xs = [p["green_start_delay_median_s"] for p in pts]
        ys = [p["false_go_frames"] for p in pts]
        ax.plot(xs, ys, "o-", label=family)
        for p, x, y in zip(pts, xs, ys):
            ax.annotate(p["setting"].split("=")[-1], (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
    for p in points:
        if p["setting"] == default and p["green_start_delay_median_s"] is not None:
            ax.plot([p["green_start_delay_median_s"]], [p["false_go_frames"]], "k*", ms=14, label="default")
    for label, x, y in marks:
        ax.plot([x], [y], "rs", ms=8, label=label)
    ax.set_yscale("symlog", linthresh=10)
    ax.set_xlabel("median green-start delay [s]")
    ax.set_ylabel("false-go frames, all episodes (symlog)")
    ax.set_title(
        f"Arbiter settings replayed on {len(points) and points[0].get('episodes', '')} recorded episodes (labels: go_frames)",
        fontsize=9,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())


def main(argv: Optional[list[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tlsim.selector.replay", description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "episodes", nargs="+", help="folders of episode JSON files (bench falsego's OUT/MODEL/episodes)"
    )
    parser.add_argument("--json", default=None, metavar="PATH")
    parser.add_argument("--plot", default=None, metavar="PATH", help="write the curve as a PNG")
    parser.add_argument(
        "--mark",
        action="append",
        default=[],
        metavar="LABEL=DELAY,FRAMES",
        help="an extra point on the plot, e.g. a closed-loop measurement",
    )
    parser.add_argument(
        "--calibration", default=None, metavar="JSON", help="calibration.json to apply to recorded raw scores"
    )
    args = parser.parse_args(argv)
    episodes = [json.loads(p.read_text()) for d in args.episodes for p in sorted(Path(d).glob("*.json"))]
    episodes = [e for e in episodes if "arbiter_inputs" in e]
    if not episodes:
        print(
            f"error: no recorded episodes in {', '.join(args.episodes)}: run python -m tlsim.bench falsego first",
            file=sys.stderr,
        )
        return 2
    default = ArbiterConfig()
    configs = grid() + [("default", default)]
    cal = None
    if args.calibration:
        from tlsim.vitlr.calibration import load_calibration  # lazy: only with --calibration

        cal = load_calibration(args.calibration)
    points = curve(episodes, configs, SceneSignals(), cal)
    for p in points:
        print(
            f"{p['setting']:<40} false-go frames {p['false_go_frames']:>4} in {p['false_go_episodes']:>2} episodes, "
            f"green-start delay median {p['green_start_delay_median_s']} s, p90 {p['green_start_delay_p90_s']} s"
        )
    if args.json:
        atomic_write_text(args.json, json.dumps({"episodes": len(episodes), "points": points}, indent=1) + "\n")
    if args.plot:
        name = next((n for n, c in configs[:-1] if c == default), None)
        marks = []
        for m in args.mark:
            label, _, xy = m.rpartition("=")
            x, y = xy.split(",")
            marks.append((label, float(x), float(y)))
        plot_curve(points, Path(args.plot), name, marks)
    return 0


if __name__ == "__main__":
    sys.exit(main())
