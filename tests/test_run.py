"""tlsim.run's comparison line: the episode's recognizer time per frame against int8, measured."""

import re

import pytest

from tlsim.loop import EpisodeSpec, build
from tlsim.run import int8_comparison


def _spec(backend, pipeline="off", perception="vitlr3"):
    return EpisodeSpec(
        scene="cross4", perception=perception, backend=backend, seed=0, duration_s=3.0, pipeline=pipeline
    )


@pytest.mark.parametrize("pipeline", ["off", "on"])
def test_the_recognizer_counts_its_frames_and_int8_is_timed_against_them(pipeline):
    spec = _spec("onnx", pipeline)
    loop = build(spec)
    try:
        loop.run()
        recognizer = loop.sensing.recognizer
        assert recognizer.frames_recognized == loop.npu_report()["frames_processed"] > 0
        assert recognizer.recognize_busy_s > 0
        line = int8_comparison(loop, spec, repeats=2)
    finally:
        loop.close()
    m = re.fullmatch(
        r"--backend int8 \(the same INT8 graph in onnxruntime\) reads a frame in (\d+) ms, "
        r"onnx took (\d+) ms: ([\d.]+)x faster",
        line,
    )
    assert m, line
    int8_ms, onnx_ms, ratio = int(m[1]), int(m[2]), float(m[3])
    assert round(1e3 * recognizer.recognize_busy_s / recognizer.frames_recognized) == onnx_ms
    assert int8_ms > 0 and ratio == pytest.approx(onnx_ms / int8_ms, abs=0.1 + 0.05 * ratio)


def test_no_comparison_for_int8_itself_or_a_recognizer_that_is_not_vitlr():
    for spec in (_spec("int8"), _spec("onnx", perception="gt-boxes")):
        loop = build(spec)
        try:
            loop.run()
            assert int8_comparison(loop, spec) is None
        finally:
            loop.close()
