"""Closed-loop behaviour on cross4: the oracle agent stops at every red, ignore_lights runs one."""

import math
from dataclasses import replace

import pytest

from tlsim.errors import TlsimError
from tlsim.loop import EgoOverride, EpisodeSpec, NpuSettings, Resources, build
from tlsim.signals import SignalState


@pytest.fixture(scope="module")
def cross4():
    with Resources() as res:  # one scene and map (and worker processes) for the module's episodes
        yield res


def _spec(agent, seed, depart_s, perception="none", duration_s=60.0, **ego_fields):
    return EpisodeSpec(
        scene="cross4",
        agent=agent,
        perception=perception,
        seed=seed,
        duration_s=duration_s,
        ego=EgoOverride(depart_s=depart_s, **ego_fields),
    )


def _run(cross4, agent, seed, depart_s, perception="none", duration_s=60.0, **ego_fields):
    return build(_spec(agent, seed, depart_s, perception, duration_s, **ego_fields), resources=cross4).run()


@pytest.mark.parametrize("seed,depart_s", [(0, 20.0), (1, 35.0), (1, 120.0), (2, 120.0), (3, 60.0)])
def test_oracle_agent_stops_at_every_red(cross4, seed, depart_s):
    result = _run(cross4, "oracle", seed, depart_s)
    s = result.summary
    assert s["red_violations"] == 0 and s["collisions"] == 0
    met_red = any(
        r.true_state == SignalState.RED and r.stop_distance_m is not None and r.stop_distance_m < 40
        for r in result.records
    )
    if met_red:
        assert s["stopped_correctly"] >= 1
    stops = [e for e in s["events"] if e["kind"] == "stopped_correctly"]
    assert len(stops) == s["stopped_correctly"]


def test_ignore_lights_runs_the_red(cross4):
    s = _run(cross4, "ignore_lights", 1, 120.0).summary
    assert s["red_violations"] >= 1
    assert s["score"] < 0.75


#: The ego 116 m before the S_in_1 line, 1 s into its red (the cycle's NS straight is red from
#: 33 s): it stops behind the queue 13 s later, so a 15 s camera episode holds the whole approach.
NEAR_RED = {"depart_s": 34.0, "depart_pos_m": 170.0}


def test_camera_loop_with_gt_boxes(cross4):
    """The full camera path: render -> ground-truth boxes -> HD-map selector -> stop_line planner."""
    result = _run(cross4, "stop_line", 0, perception="gt-boxes", duration_s=15.0, **NEAR_RED)
    s = result.summary
    assert s["red_violations"] == 0 and s["stopped_correctly"] == 1
    assert result.selector["accuracy"] > 0.8
    assert sum(result.timings.values()) > 0 and result.timings["render"] > 0
    # By distance: the bins count every frame with the line within 200 m (the headline, 120 m).
    bins = result.selector["by_distance"]
    assert list(bins) == ["0-50", "50-100", "100-150", "150-200"]
    within = [r.stop_distance_m for r in result.records if r.true_state is not None and r.stop_distance_m <= 200.0]
    assert sum(b["frames"] for b in bins.values()) == len(within)
    assert result.selector["frames"] == sum(d <= 120.0 for d in within)
    assert all(b["frames"] == b["correct"] + b["wrong"] + b["unknown"] for b in bins.values())
    assert bins["0-50"]["frames"] > 0 and bins["0-50"]["accuracy"] > 0.8 and bins["150-200"]["accuracy"] is None


def test_a_stepped_camera_loop_keeps_only_the_newest_frame(cross4):
    """The env's path (observe / apply): an episode does not hold every frame it rendered."""
    loop = build(_spec(None, 0, perception="gt-boxes", duration_s=15.0, **NEAR_RED), resources=cross4)
    loop.reset()
    for _ in range(12):
        loop.observe()
        rec = loop.apply(0.0)
        assert rec.frame is not None and rec.frame.image.shape == (384, 640, 3)
    assert [r.frame is not None for r in loop.records] == [False] * 11 + [True]
    assert all(r.vehicles is None for r in loop.records[:-1])
    loop.close()


def test_same_seed_same_trajectory(cross4):
    a = _run(cross4, "oracle", 4, 30.0, duration_s=20.0)
    b = _run(cross4, "oracle", 4, 30.0, duration_s=20.0)
    assert [(r.t_s, r.x_m, r.y_m, r.speed_mps) for r in a.records] == [
        (r.t_s, r.x_m, r.y_m, r.speed_mps) for r in b.records
    ]


def test_a_just_crossed_line_still_governs_at_a_negative_distance(cross4):
    from tlsim.loop import PAST_LINE_M

    loop = build(_spec("ignore_lights", 0, 0.0, duration_s=40.0), resources=cross4)
    loop.reset()
    seen, first = [], loop.governing()
    while not loop.done:
        obs = loop.observe()
        stop = loop.governing()
        seen.append(None if stop is None else (stop.lane_id, stop.distance_m))
        loop.apply(2.0)
        if obs.stop_distance_m is not None and obs.stop_distance_m < -PAST_LINE_M - 2.0:
            break
    loop.close()
    behind = [d for lane, d in (x for x in seen if x is not None) if lane == first.lane_id and d < 0]
    assert behind and min(behind) >= -PAST_LINE_M - 1e-6
    assert max(behind) < 0
    # Past those metres the line no longer governs: the ego is free of it.
    after = seen[seen.index((first.lane_id, min(behind))) + 1 :]
    assert after and all(x is None or x[0] != first.lane_id for x in after)


def test_nan_action_is_a_clear_error(cross4, tmp_path):
    class Bad:
        name, wants_ground_truth = "bad", False

        def reset(self):
            pass

        def act(self, obs):
            return float("nan")

    loop = build(EpisodeSpec(scene="cross4", perception="none", seed=0, duration_s=5.0), agent=Bad(), resources=cross4)
    with pytest.raises(TlsimError, match="non-finite"):
        loop.run()
    assert loop.session is None  # closed after the error


def test_npu_latency_delays_the_selected_state(cross4):
    """Through the NPU pipeline the selector sees each frame's result later; the state's age
    includes the delay, and with a slow NPU most frames are dropped but the ego still stops."""
    spec = EpisodeSpec(
        scene="cross4",
        agent="stop_line",
        perception="gt-boxes",
        seed=0,
        duration_s=15.0,
        ego=EgoOverride(**NEAR_RED),
        npu=NpuSettings(latency_s=0.15),
    )
    slow = build(spec, resources=cross4)
    result = slow.run()
    npu = slow.npu_report()
    assert npu["capture_delay_s"] == 0.03 and npu["latency_s"] == 0.15
    assert npu["frames_dropped"] > npu["frames_processed"]  # 0.15 s per frame at 15 Hz: 2 of 3 dropped
    ages = [r.selected.age_s for r in result.records if r.selected.age_s != float("inf")]
    assert min(ages) >= 0.18 - 1e-6  # capture delay + NPU latency at the least
    assert result.summary["red_violations"] == 0 and result.summary["stopped_correctly"] == 1


def test_vitlr3_onnx_closed_loop_is_deterministic(cross4):
    """The committed ViTLR-3 on the onnx backend drives the loop through the NPU pipeline; the
    same seed gives the same detections and the same score."""
    from tlsim.deploy.export import MIN_FPS_RV1126
    from tlsim.recognition.factory import make_recognizer

    # Start 86 m before the line so that the 8 s hold detections: from the arm's start the heads
    # stay 170-280 m away, 1-2 px wide, and the current ViTLR-3 rightly reports none there.
    spec = replace(_spec("stop_line", 0, 20.0, perception="vitlr3", duration_s=8.0, depart_pos_m=200.0), backend="onnx")
    runs = []
    for _ in range(2):
        loop = build(spec, recognizer=make_recognizer("vitlr3", "onnx", threads=1), resources=cross4)
        runs.append(loop.run())
        npu = loop.npu_report()
        assert npu is not None and 0.0 < npu["latency_s"] < 1.0 / MIN_FPS_RV1126  # the deployment bar
        assert npu["frames_processed"] > 0
    a, b = runs
    dets = lambda r: [
        [(d.state, round(d.score, 4), tuple(round(v, 1) for v in d.box)) for d in rec.detections]  # noqa: E731
        for rec in r.records
    ]
    assert dets(a) == dets(b)
    assert sum(len(rec.detections) for rec in a.records) > 0
    assert a.summary["score"] == b.summary["score"]


def test_spec_is_frozen_and_validated():
    spec = EpisodeSpec(scene="cross4", perception="gt-boxes", agent_args={"margin_m": 1.0})
    with pytest.raises(AttributeError):
        spec.seed = 3
    with pytest.raises(TypeError):
        spec.agent_args["margin_m"] = 2.0
    for bad, match in (
        ({"perception": "oracle"}, "unknown perception 'oracle'"),
        ({"backend": "tpu"}, "unknown backend"),
        ({"seed": -1}, "seed -1"),
        ({"duration_s": 0.0}, "not a positive finite time"),
        ({"duration_s": math.inf}, "not a positive finite time"),
        ({"renderer": "vulkan"}, "renderer"),
        ({"ego_source": "sky"}, "ego source"),
        ({"traffic_scale": -1.0}, "traffic scale"),
    ):
        with pytest.raises(TlsimError, match=match):
            EpisodeSpec(**bad)


def test_sensing_by_perception(cross4):
    """One sensing per perception: no camera for none/truth/noisy, frames for gt-boxes; truth is exact."""
    frames = {}
    for perception in ("none", "truth", "noisy", "gt-boxes"):
        loop = build(
            _spec("stop_line", 0, 34.0, perception=perception, duration_s=3.0, depart_pos_m=170.0), resources=cross4
        )
        result = loop.run()
        frames[perception] = loop.world.frames
        selected = [(r.true_state, r.selected.state) for r in result.records if r.true_state is not None]
        assert selected
        if perception == "truth":
            assert all(t == s for t, s in selected)
        if perception == "none":
            assert all(s == SignalState.UNKNOWN for _, s in selected) and result.selector["accuracy"] is None
    assert frames == {"none": False, "truth": False, "noisy": False, "gt-boxes": True}


def test_run_inside_with_is_the_same_episode(cross4):
    """``with build(spec) as loop: loop.run()`` (the README's form) runs the episode once, as ``build(spec).run()``."""
    spec = _spec("stop_line", 2, 20.0, duration_s=3.0)
    with build(spec, resources=cross4) as loop:
        inside = loop.run()
    plain = build(spec, resources=cross4).run()
    trace = lambda r: [(x.t_s, x.x_m, x.y_m, x.speed_mps) for x in r.records]  # noqa: E731
    assert trace(inside) == trace(plain) and inside.records[0].t_s == plain.records[0].t_s
    assert loop.closed
