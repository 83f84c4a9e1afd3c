"""Does an episode exercise what its case says? Checks of :class:`~tlsim.suite.case.Exercises` from the records.

A case named "yellow onset inside the dilemma zone" that never saw a yellow tests nothing; these
checks make such a case fail as ``scenario does not exercise ...`` instead of passing silently.
All distances are the ego's true front-bumper distance to the first governing stop line [m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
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
        if (
            ev["kind"] in ("crossed", "red_violation", "amber_violation")
            and ev["tls_id"] == tls_id
            and ev["lane_id"].rpartition("_")[0] == lane_edge
        ):
            return ev
    return None


def signed_past_m(stop_line, x_m: float, y_m: float) -> float:
    """How far (x, y) lies past the stop line along its heading [m] (negative: before it)."""
    cx, cy = stop_line.center
    return (x_m - cx) * math.cos(stop_line.heading_rad) + (y_m - cy) * math.sin(stop_line.heading_rad)


@dataclass(frozen=True)
class _Approach:
    """What the checks read about the ego's first governing signal.

    Attributes:
        link: the first governing stop line's link; ``edge`` its approach edge.
        cross: the first crossing event of that approach (``None`` if never crossed), at ``t_cross`` [s]
            (``inf`` when none).
        before: records up to the crossing with a stop line ahead and a true state;
            ``near``: those within :data:`ARRIVAL_M` of the line.
    """

    link: object
    edge: str
    cross: Optional[dict]
    t_cross: float
    before: list
    near: list

    def link_state(self, rec, index: int) -> Optional[SignalState]:
        """The true state of link ``index`` of this signal at record ``rec`` (``None`` when not reported)."""
        s = (rec.tls_states or {}).get(self.link.tls_id)
        return None if s is None else SignalState.from_sumo(s[index])


def evaluate(spec, records, events: list[dict], hdmap, first_stop, loc_errors, evidence) -> dict[str, dict]:
    """``{check: {"ok": bool, "detail": str}}`` for every check the case's ``exercises`` asks for."""
    ex = spec.exercises
    out: dict[str, dict] = {}
    if first_stop is None:
        return {"governing_signal": {"ok": False, "detail": "no signalized stop line ahead of the ego at departure"}}
    a = _approach(records, events, hdmap, first_stop)
    if ex.arrival is not None:
        out["arrival"] = _check_arrival(ex.arrival, a)
    if ex.neighbour_state is not None:
        out["neighbour_state"] = _check_neighbour_state(ex.neighbour_state, a, hdmap, first_stop)
    if ex.occluded_head:
        out["occluded_head"] = _check_occluded_head(evidence)
    if ex.red_after_crossing:
        out["red_after_crossing"] = _check_red_after_crossing(a, records)
    if ex.in_junction_at_red:
        out["in_junction_at_red"] = _check_in_junction_at_red(a, records, hdmap)
    if ex.stopped_past_line:
        out["stopped_past_line"] = _check_stopped_past_line(first_stop, records)
    if ex.selector_blind:
        out["selector_blind"] = _check_selector_blind(a)
    if ex.localization_lat_m is not None or ex.localization_yaw_rad is not None:
        out["localization"] = _check_localization(ex.localization_lat_m, ex.localization_yaw_rad, loc_errors)
    return out


def _approach(records, events: list[dict], hdmap, first_stop) -> _Approach:
    link = first_stop.link
    edge = hdmap.lanes[first_stop.lane_id].edge_id
    cross = first_crossing(events, link.tls_id, edge)
    t_cross = cross["t_s"] if cross else math.inf
    before = [r for r in records if r.t_s <= t_cross and r.stop_distance_m is not None and r.true_state is not None]
    near = [r for r in before if r.stop_distance_m <= ARRIVAL_M]
    return _Approach(link, edge, cross, t_cross, before, near)


def _check_arrival(arrival: str, a: _Approach) -> dict:
    near, cross = a.near, a.cross
    first = near[0].true_state if near else None
    crossed = cross["state"] if cross else "not crossed"
    if arrival == "red":
        ok = first in _RED
        detail = f"state at {ARRIVAL_M:.0f} m: {_name(first)}"
    elif arrival == "green":
        # Green the whole approach; if the ego crossed, it crossed on green (a false stop may keep it back).
        ok = bool(near) and all(r.true_state == SignalState.GREEN for r in near) and crossed in ("GREEN", "not crossed")
        detail = f"states within {ARRIVAL_M:.0f} m: {sorted({_name(r.true_state) for r in near})}, crossed on {crossed}"
    elif arrival == "red_to_green":
        ok = first in _RED and crossed == "GREEN"
        detail = f"state at {ARRIVAL_M:.0f} m: {_name(first)}, crossed on {crossed}"
    else:
        ok, detail = _yellow_arrival(arrival, a.before)
    return {"ok": bool(ok), "detail": f"{arrival}: {detail}"}


def _yellow_arrival(arrival: str, before: list) -> tuple[bool, str]:
    """``yellow_inside_dilemma`` / ``yellow_outside_dilemma``: where the ego was at yellow onset."""
    onset = _yellow_onset(before)
    if onset is None:
        return False, "no yellow onset while the ego approached"
    c = JudgeConfig()
    d, v = onset.stop_distance_m, onset.speed_mps
    bound = v * c.t_reaction_s + v * v / (2.0 * c.b_comf_mps2)
    inside = not can_stop(d, v, c.t_reaction_s, c.b_comf_mps2)
    ok = inside if arrival == "yellow_inside_dilemma" else not inside
    detail = (
        f"yellow onset at t={onset.t_s:.2f}s with d={d:.1f} m, v={v:.1f} m/s, stopping distance "
        f"{bound:.1f} m: {'inside' if inside else 'outside'} the dilemma zone"
    )
    return ok, detail


def _check_neighbour_state(neighbour_state: str, a: _Approach, hdmap, first_stop) -> dict:
    link = a.link
    want = SignalState.GREEN if neighbour_state == "green" else SignalState.RED
    others = [
        l
        for l in hdmap.links
        if l.tls_id == link.tls_id and l.group_id != link.group_id and hdmap.lanes[l.from_lane].edge_id == a.edge
    ]
    hits = [
        (r, o)
        for r in a.near
        for o in others
        if a.link_state(r, o.index) in ((want,) if want == SignalState.GREEN else _RED)
        and r.true_state != a.link_state(r, o.index)
    ]
    ok = bool(hits)
    detail = (
        f"{hits[0][1].from_lane} showed {neighbour_state} while the ego's {first_stop.lane_id} showed "
        f"{_name(hits[0][0].true_state)} at t={hits[0][0].t_s:.1f}s"
        if hits
        else f"no lane beside {first_stop.lane_id} showed {neighbour_state} while the ego's differed"
    )
    return {"ok": ok, "detail": detail}


def _check_occluded_head(evidence) -> dict:
    ok = evidence.occluded_frames >= 5
    return {
        "ok": ok,
        "detail": f"{evidence.occluded_frames} frames with a governing head below 0.5 visibility "
        f"within 100 m (min visibility {_fmt(evidence.min_visibility)})",
    }


def _check_red_after_crossing(a: _Approach, records) -> dict:
    cross = a.cross
    later = [r for r in records if r.t_s > a.t_cross and a.link_state(r, a.link.index) in _RED]
    ok = cross is not None and cross["state"] in ("GREEN", "YELLOW") and bool(later)
    detail = (
        f"crossed on {cross['state']} at t={cross['t_s']:.2f}s, red from t={later[0].t_s:.2f}s"
        if ok
        else f"crossing: {cross['state'] if cross else 'none'}; red after it: {bool(later)}"
    )
    return {"ok": ok, "detail": detail}


def _check_in_junction_at_red(a: _Approach, records, hdmap) -> dict:
    cross = a.cross
    poly = _junction_of(hdmap, a.link)
    inside = [
        r
        for r in records
        if r.t_s > a.t_cross
        and a.link_state(r, a.link.index) in _RED
        and poly is not None
        and poly.contains_point((r.x_m, r.y_m))
    ]
    ok = cross is not None and cross["state"] == "GREEN" and bool(inside)
    detail = (
        f"entered on GREEN at t={cross['t_s']:.2f}s, inside the junction on red at t={inside[0].t_s:.2f}s"
        if ok
        else f"crossing: {cross['state'] if cross else 'none'}; steps inside the junction on red: {len(inside)}"
    )
    return {"ok": ok, "detail": detail}


def _check_stopped_past_line(first_stop, records) -> dict:
    stops = [signed_past_m(first_stop.stop_line, r.x_m, r.y_m) for r in records if r.speed_mps < 0.1]
    past = [p for p in stops if 0.0 < p <= 4.0]
    ok = bool(past)
    detail = (
        f"stopped {past[0]:.2f} m past the line"
        if ok
        else f"stops at {[round(p, 2) for p in stops[:1]] or 'none'} m past the line"
    )
    return {"ok": ok, "detail": detail}


def _check_selector_blind(a: _Approach) -> dict:
    seen = sorted({r.selected.state.name for r in a.before if r.stop_distance_m <= 120.0})
    ok = seen == ["UNKNOWN"]
    return {"ok": ok, "detail": f"selector states within 120 m: {seen}"}


def _check_localization(lat_m: Optional[float], yaw_rad: Optional[float], loc_errors) -> dict:
    err = np.mean(np.array(loc_errors), axis=0) if loc_errors else np.zeros(4)
    ok = True
    if lat_m is not None:
        ok &= abs(err[1]) >= lat_m
    if yaw_rad is not None:
        ok &= abs(err[2]) >= yaw_rad
    return {"ok": bool(ok), "detail": f"mean error: lateral {err[1]:.2f} m, yaw {math.degrees(err[2]):.2f} deg"}


def _yellow_onset(records):
    for prev, rec in zip(records, records[1:]):
        if rec.true_state == SignalState.YELLOW and prev.true_state == SignalState.GREEN:
            return rec
    return None


def _junction_of(hdmap, link):
    """The outline (a matplotlib Path) of the junction the link's internal lane runs through."""
    from matplotlib.path import Path as PolyPath  # lazy: matplotlib costs 0.3 s to import; one check uses it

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
