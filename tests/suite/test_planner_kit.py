"""The planner test kit: ``python -m tlsim.suite --agent FILE`` runs stop_line's cases with another planner."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tlsim.errors import ConfigError
from tlsim.suite import planner
from tlsim.suite.case import load_cases
from tlsim.suite.runner import DEFAULT_CASES

ROOT = Path(__file__).resolve().parents[2]
#: One cheap case (true signal states, no camera) with its stop_line baseline.
KIT_CASES = Path(__file__).resolve().parent / "kit_cases"


def suite(*args, cwd=ROOT):
    cmd = [sys.executable, "-m", "tlsim.suite", "--workers", "1", "--no-video", *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=1800)


def test_cases_written_for_other_agents_are_left_out():
    cases = load_cases(DEFAULT_CASES)
    taken = planner.select_cases(cases, include_all=False)
    assert taken and all(c.spec.agent == "stop_line" for c in taken)
    assert not any("ignore_lights" in c.name or "oracle_agent" in c.name for c in taken)
    assert len(planner.select_cases(cases, include_all=True)) == len(cases)


def test_the_planner_is_judged_on_safety_and_its_file_keys_the_result(tmp_path):
    case = next(c for c in load_cases(DEFAULT_CASES) if c.name == "cross4_red_arrival")
    mine = tmp_path / "mine.py"
    mine.write_text("from agents_stub import x\n")
    swapped = planner.with_agent(case, mine)
    assert swapped.spec.agent == str(mine) and swapped.spec.expect == planner.PLANNER_EXPECT
    mine.write_text("# edited\n")
    assert planner.with_agent(case, mine).digest not in (swapped.digest, case.digest)
    ok = {"name": "a", "status": "fail", "metrics": {"red_violations": 0, "collisions": 0}}
    assert planner.unsafe(ok) is None  # a missed stop_line expectation is a note, not unsafe
    assert (
        planner.unsafe({**ok, "metrics": {"red_violations": 2, "collisions": 1}}) == "a: red_violations 2, collisions 1"
    )
    assert "error" in planner.unsafe({"name": "b", "status": "error", "reasons": ["boom"]})
    with pytest.raises(ConfigError, match="no agent file"):
        planner.resolve_agent("no_such_planner")


def test_bad_agent_and_baseline_update_are_one_line_errors(tmp_path):
    for args, frag in (
        (("--agent", str(tmp_path / "missing.py")), "no agent file"),
        (("--agent", "stop_line", "--baseline", "b.json", "--update-baseline"), "--update-baseline with --agent"),
    ):
        proc = suite(*args, "--out", str(tmp_path / "o"))
        assert proc.returncode == 2 and frag in proc.stderr and "Traceback" not in proc.stderr


def test_a_planner_that_runs_the_red_exits_nonzero_and_is_named(tmp_path):
    out = tmp_path / "kit"
    proc = suite("--cases", str(KIT_CASES), "--agent", "agents/ignore_lights.py", "--out", str(out))
    assert proc.returncode == 1, proc.stderr
    assert "UNSAFE kit_cross4_arrow_red_truth: red_violations 1" in proc.stdout
    result = json.loads((out / "results" / "kit_cross4_arrow_red_truth.json").read_text())
    assert result["agent"] == "ignore_lights.py" and result["reference_expect"]["red_violations"] == 0
    report = (out / "report.md").read_text()
    assert "Planner ignore_lights.py against stop_line" in report
    assert "| kit_cross4_arrow_red_truth | fail | 1 / 0 |" in report  # planner's reds / stop_line's baseline
    assert "Planner ignore_lights.py against stop_line" in (out / "report.html").read_text()


def test_stop_line_as_the_planner_exits_zero(tmp_path):
    proc = suite("--cases", str(KIT_CASES), "--agent", "stop_line", "--out", str(tmp_path / "kit"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "planner stop_line: no red violation, collision or error in 1 cases" in proc.stdout


@pytest.mark.slow
@pytest.mark.parametrize("agent, code", [("agents/ignore_lights.py", 1), ("agents/stop_line.py", 0)])
def test_the_fast_subset_against_a_planner(tmp_path, agent, code):
    proc = suite("--agent", agent, "--filter", "fast", "--out", str(tmp_path / "kit"), "--workers", "2")
    assert proc.returncode == code, proc.stdout + proc.stderr
    assert ("UNSAFE" in proc.stdout) == (code == 1)
