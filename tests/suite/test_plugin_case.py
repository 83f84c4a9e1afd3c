"""A suite case can name a user's recognizer and agent by path (relative to the case file)."""

import shutil
from pathlib import Path

from tlsim.suite.case import load_case
from tlsim.suite.worker import PASS, run_case

TINY = Path(__file__).parents[1] / "recognition" / "plugins" / "tiny_recognizer.py"

CASE = """\
name: plugin_cross4_red_near
description: a user's recognizer file drives the camera loop on a short approach to a red
scene: cross4
seed: 0
agent: plugins/my_agent.py
agent_args: {margin_m: 2.0}
perception: plugins/tiny_recognizer.py
perception_args: {score: 0.8}
duration_s: 6
ego: {depart_s: 34.0, depart_pos_m: 170.0}
expect: {red_violations: 0}
"""

AGENT = """\
from tlsim.planning.stop_line import StopLineParams, StopLinePlanner


def make_agent(margin_m=1.5):
    return StopLinePlanner(StopLineParams(margin_m=margin_m), name="mine")
"""


def test_a_case_runs_a_recognizer_file(tmp_path):
    (tmp_path / "plugins").mkdir()
    shutil.copy(TINY, tmp_path / "plugins" / TINY.name)
    (tmp_path / "plugins" / "my_agent.py").write_text(AGENT)
    path = tmp_path / "case.yaml"
    path.write_text(CASE)
    result = run_case(load_case(path), tmp_path / "out", video_on_failure=False)
    assert result["status"] == PASS, result["reasons"]
    assert result["perception"] == str(tmp_path / "plugins" / TINY.name)
    assert result["metrics"]["selector_accuracy"] > 0.8 and result["agent"] == "plugins/my_agent.py"
    assert (tmp_path / "out" / "cases" / "plugin_cross4_red_near" / "thumb.png").is_file()
