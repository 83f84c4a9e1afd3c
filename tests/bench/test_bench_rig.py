"""bench rig's pooling: per scene and camera setting, accuracy by distance over the seeds' episodes."""

import json

from tlsim.bench.rig import summarize, summary_lines
from tlsim.selector.stats import DISTANCE_BIN_LABELS


def _episode(path, correct_far, frames_far, rig=None):
    bins = {b: {"frames": 10, "correct": 10, "wrong": 0, "unknown": 0, "accuracy": 1.0} for b in DISTANCE_BIN_LABELS}
    bins["100-150"] = {"frames": frames_far, "correct": correct_far, "wrong": 0, "unknown": frames_far - correct_far}
    report = {"red_violations": 0, "hard_brakes": 1, "selector": {"by_distance": bins}}
    if rig:
        report["rig"] = {"frames_by_camera": rig}
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report))


def test_frames_pool_over_seeds_before_the_accuracy(tmp_path):
    _episode(tmp_path / "wide" / "arterial_0.json", 2, 20)
    _episode(tmp_path / "wide" / "arterial_1.json", 8, 10)
    _episode(tmp_path / "rig" / "arterial_0.json", 19, 20, {"wide": 100, "tele": 300})
    _episode(tmp_path / "rig" / "arterial_1.json", 10, 10, {"wide": 120, "tele": 280})
    s = summarize(tmp_path, ["arterial"], [0, 1, 2], ["wide", "rig"])
    wide, rig = s["scenes"]["arterial"]["wide"], s["scenes"]["arterial"]["rig"]
    assert wide["episodes"] == 2 and wide["hard_brakes"] == 2  # seed 2 never ran
    assert wide["by_distance"]["100-150"] == {
        "frames": 30,
        "correct": 10,
        "wrong": 0,
        "unknown": 20,
        "accuracy": 0.3333,
    }
    assert rig["by_distance"]["100-150"]["accuracy"] == 0.9667
    assert rig["frames_by_camera"] == {"wide": 220, "tele": 580}
    lines = summary_lines(s)
    assert "arterial   rig    1.000 / 1.000 / 0.967 / 1.000" in lines[2]
