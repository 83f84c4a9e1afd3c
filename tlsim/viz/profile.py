"""``profile.png``: speed against distance to the stop line, over the signal-state timeline."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tlsim.signals import SignalState

STATE_RGB = {
    SignalState.RED: "#e02020",
    SignalState.RED_YELLOW: "#ff8c00",
    SignalState.YELLOW: "#f0c000",
    SignalState.GREEN: "#20b040",
    SignalState.OFF: "#909090",
    SignalState.UNKNOWN: "#d0d0d0",
}


def plot_profile(records, out: str, title: str = "") -> str:
    """Two panels: speed vs distance to the next stop line (points coloured by the true state), and
    speed over time with the true and the selected state as colour bands. Written atomically."""
    import matplotlib  # lazy: matplotlib costs 0.3 s or more to import; only writing a profile needs it

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # lazy: see above (and after the backend is chosen)

    t = np.array([r.t_s for r in records])
    v = np.array([r.speed_mps for r in records])
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 7), gridspec_kw={"height_ratios": [3, 2]})
    for state, color in STATE_RGB.items():
        idx = [i for i, r in enumerate(records) if r.true_state == state and r.stop_distance_m is not None]
        if idx:
            ax1.scatter([records[i].stop_distance_m for i in idx], v[idx], s=6, c=color, label=f"true {state.name}")
    ax1.axvline(0.0, color="k", lw=1)
    ax1.axvspan(0.0, 5.0, color="#b0e0b0", alpha=0.4, label="correct stop zone (0-5 m)")
    ax1.invert_xaxis()
    ax1.set_xlabel("distance to the next stop line [m]")
    ax1.set_ylabel("speed [m/s]")
    ax1.legend(fontsize=7, loc="upper right")
    ax1.set_title(title or "speed profile")
    ax2.plot(t, v, color="k", lw=1.2)
    top = max(float(v.max()) if len(v) else 1.0, 1.0) * 1.15
    for k, attr in enumerate(("true", "selected")):
        for i in range(len(records) - 1):
            st = records[i].true_state if attr == "true" else records[i].selected.state
            if st is None:
                continue
            ax2.axvspan(t[i], t[i + 1], ymin=0.92 - 0.08 * k, ymax=1.0 - 0.08 * k, color=STATE_RGB[st], lw=0)
    for r in records:
        for ev in r.events:
            if ev.kind in ("red_violation", "amber_violation", "stopped_correctly", "false_stop", "collision"):
                ax2.axvline(ev.t_s, color="#5050ff" if ev.kind == "stopped_correctly" else "#ff0000", lw=1, ls="--")
                ax2.text(ev.t_s, top * 0.8, ev.kind.replace("_", " "), rotation=90, fontsize=7, va="top")
    ax2.set_ylim(0, top)
    ax2.set_xlabel("time [s]   (bands: true state on top, selected state below)")
    ax2.set_ylabel("speed [m/s]")
    fig.tight_layout()
    out_path = Path(out)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_name(f".{out_path.stem}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(out_path)
    return str(out_path)
