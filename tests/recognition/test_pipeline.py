"""Camera -> NPU timing: results arrive at capture + delay + latency; busy frames drop or queue."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from tlsim.errors import ConfigError
from tlsim.recognition.gt_boxes import GtBoxesRecognizer
from tlsim.recognition.pipeline import NpuPipeline, PipelineConfig


class _Counting(GtBoxesRecognizer):
    """Ground-truth boxes, counting the frames that reach it."""

    def __init__(self):
        super().__init__()
        self.seen = []

    def infer(self, frame):
        self.seen.append(frame.t)
        return super().infer(frame)


def _frame(t):
    return SimpleNamespace(t=t, lights=[])


def _run(cfg, period=1 / 15, n=30):
    rec = _Counting()
    pipe = NpuPipeline(rec, cfg)
    got = []
    for k in range(n):
        t = k * period
        pipe.submit(t, _frame(t), context=k)
        got += [(round(t, 4), r.context, round(r.t_ready_s, 4)) for r in pipe.poll(t)]
    return pipe, rec, got


def test_fast_npu_delivers_every_frame_one_step_late():
    pipe, rec, got = _run(PipelineConfig(capture_delay_s=0.03, npu_latency_s=0.03))
    assert pipe.dropped == 0 and len(rec.seen) == 30
    # Ready at t + 0.06 s: the next 15 Hz step (t + 0.0667 s) delivers it.
    for t_poll, k, t_ready in got:
        assert t_ready == pytest.approx(k / 15 + 0.06, abs=1e-4)
        assert t_poll == pytest.approx((k + 1) / 15, abs=1e-4)


def test_slow_npu_drops_busy_frames_by_default():
    pipe, rec, got = _run(PipelineConfig(capture_delay_s=0.0, npu_latency_s=0.1))
    # 0.1 s per frame at a 0.0667 s frame period: every other frame finds the NPU busy.
    assert pipe.dropped == 15 and len(rec.seen) == 15
    assert [k for _, k, _ in got] == list(range(0, 28, 2))


def test_slow_npu_queue_keeps_frames_in_order():
    pipe, rec, got = _run(PipelineConfig(capture_delay_s=0.0, npu_latency_s=0.1, policy="queue", max_queue=100))
    assert pipe.dropped == 0
    ks = [k for _, k, _ in got]
    assert ks == sorted(ks) and ks[:5] == [0, 1, 2, 3, 4]
    readies = [r for _, _, r in got]
    assert all(b - a == pytest.approx(0.1, abs=1e-6) for a, b in zip(readies, readies[1:]))


def test_latency_defaults_to_the_recognizers_npu_estimate():
    rec = _Counting()
    rec.npu_latency_s = lambda chip: {"rv1126": 0.04, "rv1126b": 0.025}[chip]
    assert NpuPipeline(rec, PipelineConfig(chip="rv1126b")).latency_s == 0.025
    assert NpuPipeline(GtBoxesRecognizer()).latency_s == 0.0


@pytest.mark.parametrize("kw", [{"policy": "lifo"}, {"capture_delay_s": -1}, {"chip": "rk3588"}])
def test_bad_pipeline_config_is_named(kw):
    with pytest.raises(ConfigError):
        PipelineConfig(**kw)
