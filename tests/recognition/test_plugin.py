"""Recognizers loaded by path: the contract, and clear errors for files that break it."""

from pathlib import Path

import pytest

from tlsim.errors import TlsimError
from tlsim.loop import EgoOverride, EpisodeSpec, build
from tlsim.recognition.plugin import load_recognizer
from tlsim.signals import SignalState

TINY = Path(__file__).parent / "plugins" / "tiny_recognizer.py"
COLOUR = Path(__file__).parents[2] / "docs" / "examples" / "colour_recognizer.py"


def test_load_with_arguments():
    rec = load_recognizer(str(TINY), score=0.5)
    assert rec.name == "tiny" and rec.score == 0.5


@pytest.mark.parametrize(
    "source,match",
    [
        (None, "does not exist"),
        ("raise ValueError('boom')\n", "failed to load: ValueError: boom"),
        ("x = 1\n", "defines no make_recognizer"),
        ("def make_recognizer(**kw):\n    return object()\n", "has no reset"),
        ("def make_recognizer():\n    return None\n", "make_recognizer\\(\\) in .* failed: TypeError"),
    ],
)
def test_broken_files_are_clear_errors(tmp_path, source, match):
    path = tmp_path / "mine.py"
    if source is not None:
        path.write_text(source)
    with pytest.raises(TlsimError, match=match):
        load_recognizer(str(path), score=1.0)


def test_the_docs_example_drives_the_camera_loop():
    """docs/examples/colour_recognizer.py, 116 m before a red: its colour blobs go through the selector, and it stops."""
    spec = EpisodeSpec(
        scene="cross4",
        agent="stop_line",
        perception=str(COLOUR),
        perception_args={"min_area_px": 4},
        seed=0,
        duration_s=15.0,
        ego=EgoOverride(depart_s=34.0, depart_pos_m=170.0),
    )
    loop = build(spec)
    result = loop.run()
    assert loop.world.frames and loop.sensing.recognizer.name == "colour"
    assert result.summary["red_violations"] == 0 and result.summary["stopped_correctly"] == 1
    assert result.selector["accuracy"] > 0.8 and result.selector["wrong"] == 0
    chosen = [r.selected.chosen for r in result.records if r.selected.chosen is not None]
    assert chosen and sum(d.state == SignalState.RED for d in chosen) >= 0.95 * len(
        chosen
    )  # the arbiter absorbs the rest
