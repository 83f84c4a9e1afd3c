"""Sensing over a camera rig: per-camera streams, a switch primes the new camera's history and
costs the NPU a full pass, and a rig episode on cross4 reads the telephoto far out and the wide
camera near the line."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pytest

from tlsim.loop import EgoOverride, EpisodeSpec, Outputs, build
from tlsim.loop.rig_sensing import RigRecognizer, stream_models
from tlsim.recognition.pipeline import NpuPipeline, PipelineConfig
from tlsim.recognition.vitlr import VitlrRecognizer
from tlsim.render.rig import default_rig
from tlsim.selector.camera_select import NpuBudgetError, check_npu_budget

MODELS = Path(__file__).resolve().parents[2] / "models"


@dataclass
class FakeFrame:
    camera: str
    t_s: float
    image: np.ndarray = None


class Streamed:
    """A recognizer with a history of ``history_frames`` frames, recording what it is shown."""

    history_frames = 2

    def __init__(self, log: list, name: str = "base") -> None:
        self.log, self.name = log, name

    def for_camera(self, camera=None):
        return Streamed(self.log, f"stream{len([e for e in self.log if e[0] == 'fork'])}")

    def reset(self) -> None:
        self.log.append(("reset", self.name))

    def prime(self, frames) -> None:
        self.log.append(("prime", self.name, [(f.camera, f.t_s) for f in frames]))

    def infer(self, frame) -> list:
        self.log.append(("infer", self.name, frame.camera, frame.t_s))
        return []

    def npu_latency_s(self, chip: str = "rv1126", streaming: bool = True) -> float:
        return 0.030 if streaming else 0.090


def test_a_switch_primes_the_new_cameras_last_frames_and_costs_a_full_pass():
    log: list = []
    rig = RigRecognizer(Streamed(log), default_rig())
    assert len({id(s) for s in rig.streams.values()}) == 2  # one stream per camera
    log.clear()
    shown = []
    for k, cam in enumerate(["wide", "wide", "wide", "tele", "tele", "wide"]):
        t = k / 15
        frame = FakeFrame(cam, t)
        shown.append(rig.frame_latency_s(frame))
        rig.infer(frame)
        for other in ("wide", "tele"):
            rig.remember(FakeFrame(other, t))
    # the first frame starts the stream; each later camera change is a switch with a full pass
    assert shown == [None, None, None, 0.090, None, 0.090]
    assert rig.switches == 2
    primes = [e for e in log if e[0] == "prime"]
    # the telephoto stream is primed with its two frames before t = 3/15, the wide with 3/15 and 4/15
    assert primes[0][2] == [("tele", 1 / 15), ("tele", 2 / 15)]
    assert primes[1][2] == [("wide", 3 / 15), ("wide", 4 / 15)]


def test_the_npu_pipeline_charges_the_switch_frame():
    log: list = []
    rig = RigRecognizer(Streamed(log), default_rig())
    pipe = NpuPipeline(rig, PipelineConfig(capture_delay_s=0.0))
    assert pipe.latency_s == 0.030
    pipe.submit(0.0, FakeFrame("wide", 0.0))
    pipe.submit(1 / 15, FakeFrame("tele", 1 / 15))
    pipe.submit(2 / 15, FakeFrame("tele", 2 / 15))  # arrives while the full pass still runs: dropped
    ready = pipe.poll(1.0)
    assert [round(r.t_ready_s - r.t_capture_s, 3) for r in ready] == [0.030, 0.090]
    assert pipe.dropped == 1
    assert pipe.busy_s == pytest.approx(0.120)  # the NPU time charged: streaming frame + full pass
    fixed = NpuPipeline(RigRecognizer(Streamed([]), default_rig()), PipelineConfig(npu_latency_s=0.05))
    fixed.submit(0.0, FakeFrame("wide", 0.0))
    fixed.submit(0.1, FakeFrame("tele", 0.1))
    assert [round(r.t_ready_s - r.t_capture_s, 3) for r in fixed.poll(1.0)] == [0.08, 0.08]


def _rig_episode(seed=0):
    spec = EpisodeSpec(
        scene="cross4",
        perception="gt-boxes",
        cameras="rig",
        seed=seed,
        duration_s=16.0,
        ego=EgoOverride(depart_pos_m=100.0),
        outputs=Outputs(video=False, report=False, profile=False),
    )
    loop = build(spec)
    result = loop.run()
    return loop, result


def test_a_rig_episode_reads_tele_far_out_and_wide_near_the_line_and_repeats():
    loop, result = _rig_episode()
    rig = loop.sensing.rig_report()
    assert rig["frames_by_camera"]["tele"] > 0 and rig["frames_by_camera"]["wide"] > 0 and rig["switches"] >= 1
    assert rig["models"] == {"wide": None, "tele": None}  # gt-boxes reads no model
    far = [r for r in result.records if r.stop_distance_m is not None and r.stop_distance_m > 150]
    near = [r for r in result.records if r.stop_distance_m is not None and 0 < r.stop_distance_m < 30]
    assert far and near
    assert all(r.camera == "tele" for r in far)
    assert all(r.camera == "wide" for r in near)
    assert result.summary["red_violations"] == 0
    again_loop, again = _rig_episode()
    assert again.summary == result.summary and again.selector == result.selector
    assert again_loop.sensing.rig_report() == rig


def test_the_release_reads_the_telephoto_with_its_own_model_and_both_streams_fit_the_npu():
    # models/vitlr3/cameras.json hands the telephoto to models/vitlr3_tele, whose INT8 build
    # (28.9 FPS est.) leaves room for the wide stream's 32.2: two 15 Hz streams need 30.
    base = VitlrRecognizer(MODELS / "vitlr3", "int8")
    streams = RigRecognizer(base, default_rig()).streams
    assert stream_models(streams) == {"wide": "vitlr3", "tele": "vitlr3_tele"}
    wide_s, tele_s = (streams[c].npu_latency_s("rv1126") for c in ("wide", "tele"))
    assert 1.0 / tele_s >= 25.0  # the rate of the stream the selector uses, in camera mode select
    assert check_npu_budget((wide_s + tele_s) / 2, 2, 15.0, "rv1126", "vitlr3") >= 30.0


def test_camera_mode_both_keeps_one_reading_per_frame_and_checks_the_npu_budget():
    spec = EpisodeSpec(
        scene="cross4",
        perception="gt-boxes",
        cameras="rig",
        camera_mode="both",
        duration_s=4.0,
        ego=EgoOverride(depart_pos_m=100.0),
        outputs=Outputs(video=False, report=False, profile=False),
    )
    loop = build(spec)
    result = loop.run()
    kept = loop.sensing.rig_report()["frames_by_camera"]
    assert sum(kept.values()) == len(result.records) and kept["tele"] > 0  # far out the telephoto's box wins
    with pytest.raises(NpuBudgetError, match="vitlr5"):
        build(replace(spec, perception="vitlr5", backend="int8"))
