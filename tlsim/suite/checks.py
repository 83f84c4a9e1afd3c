"""Does an episode exercise what its case says? Checks of :class:`~tlsim.suite.case.Exercises` from the records.

A case named "yellow onset inside the dilemma zone" that never saw a yellow tests nothing; these
checks make such a case fail as ``scenario does not exercise ...`` instead of passing silently.
All distances are the ego's true front-bumper distance to the first governing stop line [m].
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from tlsim.ego.idm import can_stop
from tlsim.judge import JudgeConfig
from tlsim.signals import SignalState

#: The ego "arrives" at a signal when it is this close to the stop line [m].
ARRIVAL_M = 60.0
_RED = (SignalState.RED, SignalState.RED_YELLOW)


def first_crossing(events: list[dict], tls_id: str, lane_edge: str) -> Optional[dict]:
    """The first crossing event (legal or not) of the ego's first stop line's approach."""
    for ev in events:
        if ev["kind"] in ("crossed", "red_violation", "amber_violation") and ev["tls_id"] == tls_id \
                and ev["lane_id"].rpartition("_")[0] == lane_edge:
            return ev
    return None


def signed_past_m(stop_line, x_m: float, y_m: float) -> float:
    """How far (x, y) lies past the stop line along its heading [m] (negative: before it)."""
    cx, cy = stop_line.center
    return (x_m - cx) * math.cos(stop_line.heading_rad) + (y_m - cy) * math.sin(stop_line.heading_rad)


def evaluate(spec, records, events: list[dict], hdmap, first_stop, loc_errors, evidence) -> dict[str, dict]:
    """``{check: {"ok": bool, "detail": str}}`` for every check the case's ``exercises`` asks for."""
    ex = spec.exercises
    out: dict[str, dict] = {}
    if first_stop is None:
        return {"governing_signal": {"ok": False, "detail": "no signalized stop line ahead of the ego at departure"}}
    link = first_stop.link
    edge = hdmap.lanes[first_stop.lane_id].edge_id
    cross = first_crossing(events, link.tls_id, edge)
    t_cross = cross["t_s"] if cross else math.inf
    before = [r for r in records if r.t_s <= t_cross and r.stop_distance_m is not None and r.true_state is not None]
    near = [r for r in before if r.stop_distance_m <= ARRIVAL_M]

    def link_state(rec, index: int) -> Optional[SignalState]:
        s = (rec.tls_states or {}).get(link.tls_id)
        return None if s is None else SignalState.from_sumo(s[index])

    if ex.arrival is not None:
        first = near[0].true_state if near else None
        crossed = cross["state"] if cross else "not crossed"
        if ex.arrival == "red":
            ok = first in _RED
            detail = f"state at {ARRIVAL_M:.0f} m: {_name(first)}"
        elif ex.arrival == "green":
            # Green the whole approach; if the ego crossed, it crossed on green (a false stop may keep it back).
            ok = bool(near) and all(r.true_state == SignalState.GREEN for r in near) and crossed in ("GREEN", "not crossed")
            detail = f"states within {ARRIVAL_M:.0f} m: {sorted({_name(r.true_state) for r in near})}, crossed on {crossed}"
        elif ex.arrival == "red_to_green":
            ok = first in _RED and crossed == "GREEN"
            detail = f"state at {ARRIVAL_M:.0f} m: {_name(first)}, crossed on {crossed}"
        else:
            onset = _yellow_onset(before)
            if onset is None:
                ok, detail = False, "no yellow onset while the ego approached"
            else:
                c = JudgeConfig()
                d, v = onset.stop_distance_m, onset.speed_mps
                bound = v * c.t_reaction_s + v * v / (2.0 * c.b_comf_mps2)
                inside = not can_stop(d, v, c.t_reaction_s, c.b_comf_mps2)
                ok = inside if ex.arrival == "yellow_inside_dilemma" else not inside
                detail = (f"yellow onset at t={onset.t_s:.2f}s with d={d:.1f} m, v={v:.1f} m/s, stopping distance "
                          f"{bound:.1f} m: {'inside' if inside else 'outside'} the dilemma zone")
        out["arrival"] = {"ok": bool(ok), "detail": f"{ex.arrival}: {detail}"}
    if ex.neighbour_state is not None:
        want = SignalState.GREEN if ex.neighbour_state == "green" else SignalState.RED
        others = [l for l in hdmap.links if l.tls_id == link.tls_id and l.group_id != link.group_id
                  and hdmap.lanes[l.from_lane].edge_id == edge]
        hits = [(r, o) for r in near for o in others
                if link_state(r, o.index) in ((want,) if want == SignalState.GREEN else _RED) and r.true_state != link_state(r, o.index)]
        ok = bool(hits)
        detail = (f"{hits[0][1].from_lane} showed {ex.neighbour_state} while the ego's {first_stop.lane_id} showed "
                  f"{_name(hits[0][0].true_state)} at t={hits[0][0].t_s:.1f}s" if hits
                  else f"no lane beside {first_stop.lane_id} showed {ex.neighbour_state} while the ego's differed")
        out["neighbour_state"] = {"ok": ok, "detail": detail}
    if ex.occluded_head:
        ok = evidence.occluded_frames >= 5
        out["occluded_head"] = {"ok": ok, "detail": f"{evidence.occluded_frames} frames with a governing head below 0.5 visibility "
                                                    f"within 100 m (min visibility {_fmt(evidence.min_visibility)})"}
    if ex.red_after_crossing:
        later = [r for r in records if r.t_s > t_cross and link_state(r, link.index) in _RED]
        ok = cross is not None and cross["state"] in ("GREEN", "YELLOW") and bool(later)
        detail = (f"crossed on {cross['state']} at t={cross['t_s']:.2f}s, red from t={later[0].t_s:.2f}s" if ok
                  else f"crossing: {cross['state'] if cross else 'none'}; red after it: {bool(later)}")
        out["red_after_crossing"] = {"ok": ok, "detail": detail}
    if ex.in_junction_at_red:
        poly = _junction_of(hdmap, link)
        inside = [r for r in records if r.t_s > t_cross and link_state(r, link.index) in _RED
                  and poly is not None and poly.contains_point((r.x_m, r.y_m))]
        ok = cross is not None and cross["state"] == "GREEN" and bool(inside)
        detail = (f"entered on GREEN at t={cross['t_s']:.2f}s, inside the junction on red at t={inside[0].t_s:.2f}s" if ok
                  else f"crossing: {cross['state'] if cross else 'none'}; steps inside the junction on red: {len(inside)}")
        out["in_junction_at_red"] = {"ok": ok, "detail": detail}
    if ex.stopped_past_line:
        stops = [signed_past_m(first_stop.stop_line, r.x_m, r.y_m) for r in records if r.speed_mps < 0.1]
        past = [p for p in stops if 0.0 < p <= 4.0]
        ok = bool(past)
        detail = (f"stopped {past[0]:.2f} m past the line" if ok
                  else f"stops at {[round(p, 2) for p in stops[:1]] or 'none'} m past the line")
        out["stopped_past_line"] = {"ok": ok, "detail": detail}
    if ex.selector_blind:
        seen = sorted({r.selected.state.name for r in before if r.stop_distance_m <= 120.0})
        ok = seen == ["UNKNOWN"]
        out["selector_blind"] = {"ok": ok, "detail": f"selector states within 120 m: {seen}"}
    if ex.localization_lat_m is not None or ex.localization_yaw_rad is not None:
        err = np.mean(np.array(loc_errors), axis=0) if loc_errors else np.zeros(4)
        ok = True
        if ex.localization_lat_m is not None:
            ok &= abs(err[1]) >= ex.localization_lat_m
        if ex.localization_yaw_rad is not None:
            ok &= abs(err[2]) >= ex.localization_yaw_rad
        out["localization"] = {"ok": bool(ok), "detail": f"mean error: lateral {err[1]:.2f} m, yaw {math.degrees(err[2]):.2f} deg"}
    return out


def _yellow_onset(records):
    for prev, rec in zip(records, records[1:]):
        if rec.true_state == SignalState.YELLOW and prev.true_state == SignalState.GREEN:
            return rec
    return None


def _junction_of(hdmap, link):
    """The outline (a matplotlib Path) of the junction the link's internal lane runs through."""
    from matplotlib.path import Path as PolyPath

    via = hdmap.lanes.get(link.via_lane)
    if via is None:
        return None
    mid = via.shape[len(via.shape) // 2]
    for j in hdmap.junctions.values():
        if len(j.shape) >= 3:
            poly = PolyPath(j.shape)
            if poly.contains_point(mid):
                return poly
    return None


def _name(state) -> str:
    return "none" if state is None else state.name


def _fmt(x) -> str:
    return "-" if x is None else f"{x:.2f}"
