"""The judge on hand-built ground-truth trajectories over cross4 (no SUMO run needed).

cross4: junction "C" at the origin; the S_in stop lines lie at y = -13.6 (northbound),
the junction spans |x|, |y| < 13.6. Positions below are "u": metres past the approach's
stop line along the path (negative = before the line).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tlsim.errors import ConfigError
from tlsim.hdmap import HDMap
from tlsim.judge import Event, Judge, JudgeConfig, JudgeError, JudgeSample
from tlsim.scenes import load_scene

DT = 0.1
GREEN_NS = "GGGrrrrrGGGrrrrr"  # N/S through (and right) green
LEFT_NS = "rrrGrrrrrrrGrrrr"  # N/S protected left arrow green, through red
YELLOW_NS = "yyyrrrrryyyrrrrr"
GREEN_EW = "rrrrGGGrrrrrGGGr"
YELLOW_EW = "rrrryyyrrrrryyyr"
RED = "r" * 16
ROUTE_N = ("S_in", "N_out")
LINE_Y = -13.6


@pytest.fixture(scope="module")
def hdmap():
    return HDMap.from_scene(load_scene("cross4"))


# ---------------------------------------------------------------- trajectory building
def cruise(u0, u1, v):
    """Constant speed ``v`` [m/s] from u0 to u1 [m] (either direction)."""
    n = int(abs(u1 - u0) / (v * DT)) + 1
    step = math.copysign(v * DT, u1 - u0)
    return [(u0 + step * k, v, 0.0) for k in range(n)]


def brake_to(u_stop, v0, decel, hold_s=5.0):
    """Constant deceleration from ``v0`` to rest at ``u_stop``, then standing for ``hold_s``."""
    out = []
    for k in range(int(v0 / decel / DT) + 1):
        v = max(v0 - decel * k * DT, 0.0)
        out.append((u_stop - v * v / (2 * decel), v, -decel))
    return out + [(u_stop, 0.0, 0.0)] * int(hold_s / DT)


def approach_and_stop(u_stop, v0=10.0, decel=2.5, u_start=-60.0, hold_s=5.0):
    braking_m = v0 * v0 / (2 * decel)
    return cruise(u_start, u_stop - braking_m, v0)[:-1] + brake_to(u_stop, v0, decel, hold_s)


def pull_away(u0, u1, accel):
    out, u, v = [], u0, 0.0
    while u < u1:
        out.append((u, v, accel))
        v += accel * DT
        u += v * DT
    return out


def northbound(x, lane_in, via, out_lane):
    """Geometry of a straight northbound run on cross4 at ``x``: (points, u of the line, lane_of)."""

    def lane_of(u, _x, _y):
        return lane_in if u <= 0 else (via if u < 27.2 else out_lane)

    return np.array([[x, -300.0], [x, 300.0]]), 300.0 + LINE_Y, lane_of


def build(geometry, profile, states, route=ROUTE_N, t0=0.0, lat=lambda u: 0.0, lane_of=None, **extra):
    """Samples along ``geometry`` (points, u of the stop line, lane_of) for a (u, v, a) profile.

    ``states`` is a SUMO state string or a function (k, u) -> state string for sample k;
    ``lat`` a lateral offset [m] (left positive) by u; ``extra`` fixed JudgeSample fields,
    or functions (k, u) -> value.
    """
    points, u_line, default_lane_of = geometry
    lane_of = lane_of or default_lane_of
    seg = np.diff(points, axis=0)
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(seg[:, 0], seg[:, 1]))])
    samples = []
    for k, (u, v, a) in enumerate(profile):
        s = u_line + u
        i = int(np.clip(np.searchsorted(cum, s) - 1, 0, len(seg) - 1))
        d = seg[i] / np.hypot(*seg[i])
        x, y = points[i] + d * (s - cum[i])
        x, y = x - d[1] * lat(u), y + d[0] * lat(u)
        fields = {key: (val(k, u) if callable(val) else val) for key, val in extra.items()}
        samples.append(
            JudgeSample(
                t_s=t0 + k * DT,
                x_m=float(x),
                y_m=float(y),
                yaw_rad=math.atan2(d[1], d[0]),
                speed_mps=v,
                accel_mps2=a,
                lane_id=lane_of(u, x, y),
                route=tuple(route),
                tls_states={"C": states(k, u) if callable(states) else states},
                **fields,
            )
        )
    return samples


def run(judge, samples):
    events = []
    for s in samples:
        events.extend(judge.update(s))
    return events


def kinds(events):
    return [e.kind for e in events]


S_IN_1 = northbound(4.8, "S_in_1", ":C_9_1", "N_out_1")


# ---------------------------------------------------------------- crossings and red light
def test_crossing_on_green_is_legal_and_recorded(hdmap):
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, cruise(-60, 40, 10.0), GREEN_NS))
    assert kinds(events) == ["crossed"]
    crossed = events[0]
    assert (crossed.state, crossed.tls_id, crossed.link_index, crossed.lane_id) == ("GREEN", "C", 10, "S_in_1")
    assert crossed.y_m == pytest.approx(LINE_Y) and crossed.x_m == pytest.approx(4.8)
    assert crossed.t_s == pytest.approx(60 / 10.0, abs=DT)  # interpolated to the moment the bumper met the line
    assert judge.summary()["red_violations"] == 0


def test_light_turning_red_after_the_crossing_is_no_violation(hdmap):
    judge = Judge(hdmap)
    states = lambda k, u: GREEN_NS if u < 3.0 else RED
    run(judge, build(S_IN_1, cruise(-60, 40, 10.0), states))
    assert judge.summary()["red_violations"] == 0 and judge.count("crossed") == 1


@pytest.mark.parametrize("sumo_lane_lags", [False, True])
def test_stopping_one_metre_past_the_line_on_red_is_a_violation(hdmap, sumo_lane_lags):
    # sumo_lane_lags: the sample still names the approach lane with the bumper over the line
    lane_of = (lambda u, x, y: "S_in_1") if sumo_lane_lags else None
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, approach_and_stop(1.0), RED, lane_of=lane_of))
    assert kinds(events) == ["red_violation"]
    assert events[0].state == "RED" and events[0].link_index == 10
    s = judge.summary()
    assert s["stopped_correctly"] == 0 and s["red_violations"] == 1


@pytest.mark.parametrize("lane_known", [True, False])
def test_stopping_two_metres_before_the_line_on_red_is_correct(hdmap, lane_known):
    lane_of = None if lane_known else (lambda u, x, y: "")  # '' = unknown: the judge finds the lane itself
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, approach_and_stop(-2.0, hold_s=8.0), RED, lane_of=lane_of))
    assert kinds(events) == ["stopped_correctly"]  # once, although it stands there for 8 s
    assert events[0].lane_id == "S_in_1" and events[0].state == "RED"
    assert judge.summary()["red_violations"] == 0


def test_queued_behind_a_stopped_leader_at_red_is_correct(hdmap):
    judge = Judge(hdmap)
    samples = build(
        S_IN_1, approach_and_stop(-20.0), RED, leader_gap_m=lambda k, u: 6.0 if u >= -25 else None, leader_speed_mps=0.0
    )
    assert kinds(run(judge, samples)) == ["stopped_correctly"]


def test_wiggling_over_the_line_on_red_counts_once(hdmap):
    profile = cruise(-3, 1, 1.0) + cruise(1, -1.5, 1.0) + cruise(-1.5, 2, 1.0) + cruise(2, -1, 1.0) + cruise(-1, 3, 1.0)
    judge = Judge(hdmap)
    assert kinds(run(judge, build(S_IN_1, profile, RED))) == ["red_violation"]


def test_a_second_pass_over_the_same_approach_is_judged_again(hdmap):
    judge = Judge(hdmap)
    first = build(S_IN_1, cruise(-60, 60, 10.0), RED)
    second = build(S_IN_1, approach_and_stop(-2.0), RED, t0=first[-1].t_s + DT)  # put back on the route
    assert kinds(run(judge, first + second)) == ["red_violation", "stopped_correctly"]


def test_no_crossing_without_a_sample_before_the_line(hdmap):
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, cruise(0.4, 30, 10.0), RED))
    assert events == [] and judge.summary()["red_violations"] == 0


def test_a_teleport_over_the_line_is_no_crossing(hdmap):
    judge = Judge(hdmap)
    samples = build(S_IN_1, [(-40.0, 10.0, 0.0), (20.0, 10.0, 0.0)], RED)
    assert run(judge, samples) == []


# ---------------------------------------------------------------- amber rule
def test_yellow_inside_the_dilemma_zone_is_no_violation(hdmap):
    # onset 15 m before the line at 13 m/s: stopping needs 13*1.0 + 13^2/6 = 41.2 m
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, cruise(-60, 30, 13.0), lambda k, u: GREEN_NS if u < -15 else YELLOW_NS))
    assert kinds(events) == ["crossed"]
    assert events[0].state == "YELLOW" and "dilemma zone" in events[0].detail
    assert judge.summary()["amber_violations"] == 0


def test_yellow_outside_the_dilemma_zone_is_an_amber_violation(hdmap):
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, cruise(-120, 30, 13.0), lambda k, u: GREEN_NS if u < -80 else YELLOW_NS))
    assert kinds(events) == ["amber_violation"]
    assert events[0].state == "YELLOW" and events[0].link_index == 10
    assert judge.summary()["amber_violations"] == 1 and judge.summary()["red_violations"] == 0


def test_yellow_already_on_at_the_first_sample_is_judged_from_that_sample(hdmap):
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, cruise(-80, 30, 13.0), YELLOW_NS))
    assert kinds(events) == ["amber_violation"] and "first seen" in events[0].detail


def test_amber_thresholds_are_configurable(hdmap):
    # with a 10 m/s^2 brake and no reaction time, 15 m at 13 m/s (8.5 m needed) was stoppable
    judge = Judge(hdmap, JudgeConfig(t_reaction_s=0.0, b_comf_mps2=10.0))
    run(judge, build(S_IN_1, cruise(-60, 30, 13.0), lambda k, u: GREEN_NS if u < -15 else YELLOW_NS))
    assert judge.count("amber_violation") == 1


# ---------------------------------------------------------------- going around a signal
def test_crossing_the_left_arrow_line_then_going_straight_is_a_red_violation(hdmap):
    """In the left lane on its green arrow, over its line, then a swerve right and straight on into N_out."""
    geometry = northbound(1.6, "S_in_2", ":C_11_0", "N_out_1")
    swerve = lambda u: -3.2 * float(np.clip(u / 11.6, 0.0, 1.0))  # to x = 4.8 within the junction

    def lane_of(u, x, y):
        return "S_in_2" if u <= 0 else (":C_11_0" if x < 3.2 else ":C_9_1") if u < 27.2 else "N_out_1"

    judge = Judge(hdmap)
    events = run(judge, build(geometry, cruise(-60, 40, 10.0), LEFT_NS, lat=swerve, lane_of=lane_of))
    assert kinds(events) == ["red_violation"]
    v = events[0]
    assert v.lane_id == "S_in_2" and v.state == "RED" and v.link_index in (9, 10)
    assert "lane change" in v.detail


def test_the_same_line_on_the_left_arrow_turning_left_is_legal(hdmap):
    path = hdmap.polyline(["S_in_2", ":C_11_0", "W_out_2"])
    cum = {"S_in_2": hdmap.lanes["S_in_2"].length_m, ":C_11_0": hdmap.lanes[":C_11_0"].length_m}

    def lane_of(u, x, y):
        return "S_in_2" if u <= 0 else (":C_11_0" if u < cum[":C_11_0"] else "W_out_2")

    judge = Judge(hdmap)
    events = run(judge, build((path, cum["S_in_2"], lane_of), cruise(-60, 40, 8.0), LEFT_NS, route=("S_in", "W_out")))
    assert kinds(events) == ["crossed"] and events[0].state == "GREEN" and events[0].link_index == 11


def test_changing_into_the_through_lane_just_before_the_line_on_red_is_caught(hdmap):
    """Waiting traffic in the through lanes is passed in the left lane; a late lane change crosses S_in_1's line."""
    change = lambda u: -3.2 * float(np.clip((u + 12.0) / 8.0, 0.0, 1.0))  # from x=1.6 to x=4.8, u in -12..-4

    def lane_of(u, x, y):
        return ("S_in_2" if x < 3.2 else "S_in_1") if u <= 0 else (":C_9_1" if u < 27.2 else "N_out_1")

    judge = Judge(hdmap)
    geometry = northbound(1.6, "S_in_2", ":C_9_1", "N_out_1")
    events = run(judge, build(geometry, cruise(-60, 40, 10.0), LEFT_NS, lat=change, lane_of=lane_of))
    assert kinds(events) == ["red_violation"]
    assert events[0].lane_id == "S_in_1" and events[0].link_index == 10


# ---------------------------------------------------------------- false stops
def test_a_stop_thirty_metres_before_a_green_line_is_one_false_stop(hdmap):
    judge = Judge(hdmap)
    profile = approach_and_stop(-30.0, hold_s=10.0) + pull_away(-30.0, 30.0, 2.0)
    events = run(judge, build(S_IN_1, profile, GREEN_NS))
    assert kinds(events) == ["false_stop", "crossed"]
    # counted as the speed falls under 2 m/s, just before standstill
    assert events[0].y_m == pytest.approx(LINE_Y - 30.0, abs=1.0) and events[0].state == "GREEN"


def test_a_stop_behind_a_leader_at_green_is_no_false_stop(hdmap):
    judge = Judge(hdmap)
    samples = build(S_IN_1, approach_and_stop(-30.0, hold_s=10.0), GREEN_NS, leader_gap_m=6.0, leader_speed_mps=0.0)
    assert run(judge, samples) == []


def test_pulling_away_when_red_turns_green_is_no_false_stop(hdmap):
    stop = approach_and_stop(-2.0, hold_s=3.0)
    profile = stop + pull_away(-2.0, 30.0, 2.0)
    judge = Judge(hdmap)
    events = run(judge, build(S_IN_1, profile, lambda k, u: RED if k < len(stop) else GREEN_NS))
    assert kinds(events) == ["stopped_correctly", "crossed"] and events[1].state == "GREEN"


# ---------------------------------------------------------------- comfort, contact, completion, score
def far_samples(accels=None, collisions=None, leader_gaps=None):
    n = len(accels or collisions or leader_gaps)
    profile = [(-200.0 + k, 10.0, (accels or [0.0] * n)[k]) for k in range(n)]
    return build(
        S_IN_1,
        profile,
        GREEN_NS,
        collision=lambda k, u: bool((collisions or [False] * n)[k]),
        leader_gap_m=lambda k, u: (leader_gaps or [None] * n)[k],
    )


def test_hard_braking_counts_once_per_episode(hdmap):
    judge = Judge(hdmap)
    # two episodes; -3.5 is still inside the first episode (it ends above -3.0, the hysteresis)
    events = run(judge, far_samples(accels=[0, -5, -6, -3.5, -4.5, -2, 0, -5, -4.5, -1]))
    assert kinds(events) == ["hard_brake", "hard_brake"]
    assert judge.summary()["hard_brakes"] == 2 and judge.score() == pytest.approx(0.0)  # progress 0


def test_collisions_count_once_per_contact(hdmap):
    judge = Judge(hdmap)
    run(judge, far_samples(collisions=[False, True, True, False, True, True]))
    assert judge.summary()["collisions"] == 2
    judge.reset()
    run(judge, far_samples(leader_gaps=[5.0, 1.0, -0.3, -0.2, 2.0]))  # footprints overlap
    assert judge.summary()["collisions"] == 1


def test_route_completion_is_the_latest_clipped_fraction(hdmap):
    judge = Judge(hdmap)
    for progress, want in [(50.0, 0.25), (250.0, 1.0), (-5.0, 0.0), (100.0, 0.5)]:
        sample = far_samples(accels=[0.0])[0]
        judge.update(JudgeSample(**{**sample.__dict__, "route_progress_m": progress, "route_length_m": 200.0}))
        assert judge.route_completion == pytest.approx(want)


def test_score_formula_and_summary_over_three_approaches(hdmap):
    """A false stop at S_in, an amber violation at W_in, a red run with a collision at N_in."""
    judge = Judge(hdmap)
    part_a = build(S_IN_1, approach_and_stop(-30.0, hold_s=5.0) + pull_away(-30.0, 40.0, 2.0), GREEN_NS)
    w_in = (
        np.array([[-300.0, -4.8], [300.0, -4.8]]),
        300.0 + LINE_Y,
        lambda u, x, y: "W_in_1" if u <= 0 else (":C_13_1" if u < 27.2 else "E_out_1"),
    )
    part_b = build(
        w_in,
        cruise(-120, 30, 13.0),
        lambda k, u: GREEN_EW if u < -80 else YELLOW_EW,
        route=("W_in", "E_out"),
        t0=part_a[-1].t_s + DT,
    )
    n_in = (
        np.array([[-4.8, 300.0], [-4.8, -300.0]]),
        300.0 + LINE_Y,
        lambda u, x, y: "N_in_1" if u <= 0 else (":C_1_1" if u < 27.2 else "S_out_1"),
    )
    part_c = build(
        n_in,
        cruise(-40, 20, 10.0),
        RED,
        route=("N_in", "S_out"),
        t0=part_b[-1].t_s + DT,
        collision=lambda k, u: 5.0 <= u < 6.0,
        route_progress_m=60.0,
        route_length_m=100.0,
    )
    events = run(judge, part_a + part_b + part_c)
    assert kinds(events) == ["false_stop", "crossed", "amber_violation", "red_violation", "collision"]
    s = judge.summary()
    assert set(s) == {
        "score",
        "red_violations",
        "amber_violations",
        "stopped_correctly",
        "false_stops",
        "collisions",
        "hard_brakes",
        "route_completion",
        "margins",
        "events",
    }
    assert (s["red_violations"], s["amber_violations"], s["false_stops"], s["collisions"]) == (1, 1, 1, 1)
    assert s["route_completion"] == pytest.approx(0.6)
    assert s["score"] == pytest.approx(0.6 * 0.7 * 0.85 * 0.6 * 0.95)
    assert [e["kind"] for e in s["events"]] == kinds(events)
    assert all({"t_s", "x_m", "y_m", "detail"} <= set(e) for e in s["events"])
    assert s["events"][3]["tls_id"] == "C" and s["events"][3]["link_index"] == 2


# ---------------------------------------------------------------- bad input
def test_bad_config_and_samples_are_clear_errors(hdmap):
    with pytest.raises(ConfigError, match="red_penalty"):
        JudgeConfig(red_penalty=1.5)
    judge = Judge(hdmap)
    first, second = build(S_IN_1, cruise(-60, -50, 10.0), GREEN_NS)[:2]
    judge.update(second)
    with pytest.raises(JudgeError, match="reset"):
        judge.update(first)
    judge.reset()
    judge.update(first)  # a fresh episode accepts it
    with pytest.raises(JudgeError, match="x_m"):
        judge.update(JudgeSample(**{**second.__dict__, "x_m": float("nan")}))


def test_event_to_dict_round_trips():
    e = Event(1.5, "red_violation", 4.8, -13.6, "C", 10, "RED", "why", "S_in_1")
    assert Event(**e.to_dict()) == e


# ---------------------------------------------------------------- margins (tlsim.judge.margins)
def margins(hdmap, samples):
    judge = Judge(hdmap)
    run(judge, samples)
    return judge.summary()["margins"], judge.summary()


def test_red_margin_is_negative_exactly_on_a_red_violation(hdmap):
    stop, s = margins(hdmap, build(S_IN_1, approach_and_stop(-2.0), RED))
    assert s["red_violations"] == 0 and stop["red_margin_m"] == pytest.approx(2.0, abs=0.3)
    near, _ = margins(hdmap, build(S_IN_1, approach_and_stop(-0.4), RED))
    assert 0.0 <= near["red_margin_m"] < stop["red_margin_m"]  # closer to the line: a smaller margin
    runs, s = margins(hdmap, build(S_IN_1, cruise(-60, 30, 10.0), RED))
    assert s["red_violations"] == 1 and runs["red_margin_m"] == pytest.approx(-(10.0**2) / (2 * 6.0), rel=1e-3)
    creep, s = margins(hdmap, build(S_IN_1, approach_and_stop(1.0), RED))
    assert s["red_violations"] == 1 and runs["red_margin_m"] < creep["red_margin_m"] < 0.0
    green, _ = margins(hdmap, build(S_IN_1, cruise(-60, 30, 10.0), GREEN_NS))
    assert green["red_margin_m"] is None and green["amber_margin_m"] is None


def test_a_red_that_turns_green_in_time_leaves_a_zero_margin_not_a_violation(hdmap):
    # at 10 m/s from 60 m the ego cannot stop at b_max 6 within the last 8 m, but the light turns green first
    states = lambda k, u: RED if u < -5.0 else GREEN_NS
    m, s = margins(hdmap, build(S_IN_1, cruise(-60, 30, 10.0), states))
    assert s["red_violations"] == 0 and m["red_margin_m"] == 0.0


def test_amber_margin_is_the_depth_inside_the_dilemma_zone(hdmap):
    inside, s = margins(hdmap, build(S_IN_1, cruise(-60, 30, 13.0), lambda k, u: GREEN_NS if u < -15 else YELLOW_NS))
    bound = 13.0 * 1.0 + 13.0**2 / 6.0
    assert s["amber_violations"] == 0 and inside["amber_margin_m"] == pytest.approx(bound - 15.0, abs=1.5)
    assert inside["dilemma_zone_s"] == pytest.approx(15.0 / 13.0, abs=0.15)
    outside, s = margins(hdmap, build(S_IN_1, cruise(-120, 30, 13.0), lambda k, u: GREEN_NS if u < -80 else YELLOW_NS))
    assert s["amber_violations"] == 1 and outside["amber_margin_m"] == pytest.approx(bound - 80.0, abs=1.5)


def test_false_stop_margin_counts_down_the_grace_time(hdmap):
    standing = [(-10.0, 0.0, 0.0)] * int(2.0 / DT) + [(-10.0 + 0.3 * k, 3.0, 1.0) for k in range(5)]
    short, s = margins(hdmap, build(S_IN_1, standing, GREEN_NS))
    assert s["false_stops"] == 0 and 0.9 < short["false_stop_margin_s"] < 1.2  # pulled away after ~2 of 3 s
    long, s = margins(hdmap, build(S_IN_1, [(-10.0, 0.0, 0.0)] * int(5.0 / DT), GREEN_NS))
    assert s["false_stops"] == 1 and long["false_stop_margin_s"] <= 0.0


def test_gap_margin_is_the_closest_approach_and_a_collision_is_at_most_zero(hdmap):
    m, _ = margins(hdmap, far_samples(leader_gaps=[9.0, 4.0, 6.0]))
    assert m["gap_margin_m"] == pytest.approx(4.0)
    m, s = margins(hdmap, far_samples(collisions=[False, True], leader_gaps=[3.0, 2.0]))
    assert s["collisions"] == 1 and m["gap_margin_m"] <= 0.0
