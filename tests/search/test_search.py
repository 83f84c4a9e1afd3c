"""python -m tlsim.search end to end on the planted weak stack (true signal states: seconds per trial)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
CASE = HERE / "cases" / "cross4_weak_stack.yaml"
SPACE = HERE / "cases" / "space_weak.yaml"


def search(*args):
    cmd = [sys.executable, "-m", "tlsim.search", "--case", str(CASE), *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=1800)


def trials(out):
    return [json.loads(p.read_text()) for p in sorted((out / "trials").glob("[0-9]*.json"))]


def test_a_five_trial_search_runs_reports_and_resumes(tmp_path):
    out = tmp_path / "s"
    proc = search("--space", str(SPACE), "--trials", "5", "--seed", "3", "--out", str(out), "--no-reduce")
    assert proc.returncode in (0, 1), proc.stderr
    first = trials(out)
    assert [t["number"] for t in first] == [0, 1, 2, 3, 4]
    assert all(t["status"] != "error" for t in first) and any(t["margin"] is not None for t in first)
    assert (out / "study.db").is_file() and (out / "report.html").is_file()
    report = (out / "report.html").read_text()
    assert "plots/convergence.png" in report and "plots/param_1.png" in report and "Best trials" in report
    # a 3-trial search resumed to 5 gives the uninterrupted search's five trials: the first three
    # are kept, and the sampler goes on from the stored study as if it had never stopped
    resumed = tmp_path / "r"
    search("--space", str(SPACE), "--trials", "3", "--seed", "3", "--out", str(resumed), "--no-reduce")
    kept = trials(resumed)
    proc = search("--space", str(SPACE), "--trials", "5", "--seed", "3", "--out", str(resumed), "--no-reduce")
    assert proc.returncode in (0, 1), proc.stderr
    again = trials(resumed)
    assert len(again) == 5 and [t["values"] for t in again[:3]] == [t["values"] for t in kept]
    assert [(t["values"], t["margin"]) for t in again] == [(t["values"], t["margin"]) for t in first]


def test_a_failure_is_reduced_written_and_reproduced_by_the_suite(tmp_path):
    space = tmp_path / "space.yaml"  # one value, known to make the weak stack run the red
    space.write_text("objective: red_margin_m\nparameters:\n  ego.depart_s: {choice: [13.3]}\n  seed: {choice: [0]}\n")
    out, found = tmp_path / "s", tmp_path / "found"
    proc = search("--space", str(space), "--trials", "1", "--out", str(out), "--add-to", str(found))
    assert proc.returncode == 1, proc.stderr
    (case,) = found.glob("*.yaml")
    assert f"FOUND {case}" in proc.stdout
    text = case.read_text()
    assert text.startswith("# Found by tlsim.search: python -m tlsim.search") and "red_violations: 0" in text
    assert "group: found" in text and "depart_s: 13.3" in text and "seed:" in text
    failures = json.loads((out / "failures.json").read_text())
    # seed 0 is the case's own value: nothing to reduce there; the departure is needed
    assert failures[0]["values"] == {"ego.depart_s": 13.3, "seed": 0}
    assert [s["path"] for s in failures[0]["steps"]] == ["ego.depart_s"] and not failures[0]["steps"][0]["still_fails"]
    check = subprocess.run(
        [sys.executable, "-m", "tlsim.suite", "--cases", str(found), "--out", str(tmp_path / "chk"), "--no-video"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=900,
    )
    assert f"FAIL {case.stem}: expected red_violations 0, got 1" in check.stdout
    assert "Failures (reduced)" in (out / "report.html").read_text()


def test_bad_input_is_one_line(tmp_path):
    bad = tmp_path / "space.yaml"
    bad.write_text("objective: red\nparameters: {seed: {int: [0, 1]}}\n")
    proc = search("--space", str(bad), "--trials", "2", "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "is not a margin" in proc.stderr


def test_local_and_ray_give_the_same_trials(tmp_path):
    pytest.importorskip("ray.tune")
    space = tmp_path / "space.yaml"
    space.write_text("objective: red_margin_m\nparameters:\n  ego.depart_s: {range: [10.0, 25.0]}\n")
    runs = {}
    for backend in ("local", "ray"):
        out = tmp_path / backend
        proc = search("--space", str(space), "--trials", "2", "--out", str(out), "--backend", backend, "--no-reduce")
        assert proc.returncode in (0, 1), proc.stderr[-2000:]
        runs[backend] = [(t["number"], t["values"], t["margin"]) for t in trials(out)]
    assert runs["local"] == runs["ray"] and len(runs["local"]) == 2


def test_a_hung_trial_is_an_error_and_the_search_goes_on(tmp_path):
    """The local backend's trials run in isolated workers with a wall-clock limit (tlsim.suite.pool)."""
    faults = ROOT / "tests" / "suite" / "fault_cases"
    case = tmp_path / "hang.yaml"
    case.write_text(
        (faults / "sleeper.yaml").read_text().replace("agents/sleeper.py", str(faults / "agents" / "sleeper.py"))
    )
    space = tmp_path / "space.yaml"
    space.write_text("objective: red_margin_m\nparameters:\n  seed: {int: [0, 10]}\n")
    out = tmp_path / "s"
    cmd = [sys.executable, "-m", "tlsim.search", "--case", str(case), "--space", str(space), "--trials", "2"]
    proc = subprocess.run(
        cmd + ["--out", str(out), "--trial-timeout", "10", "--no-reduce"], capture_output=True, text=True, timeout=600
    )
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    got = trials(out)
    assert [t["number"] for t in got] == [0, 1] and all(t["status"] == "error" for t in got)
    assert got[0]["cause"]["kind"] == "timeout" and "values" in got[0] and got[0]["violation"] is False
    assert "sleeping forever" in " ".join(got[0]["cause"]["log_tail"])


def test_a_study_folder_resumes_from_another_checkout_but_refuses_another_search(tmp_path):
    """The folder's identity is the case and space by content, not by path: a study copied to a
    new machine or checkout resumes there; a changed case is refused with the named fix."""
    from tlsim.errors import ConfigError
    from tlsim.search.runner import SearchOptions, _claim, search_identity

    here, there = tmp_path / "a", tmp_path / "b"
    for d in (here, there):
        d.mkdir()
        (d / CASE.name).write_text(CASE.read_text())
    out = tmp_path / "out"
    _claim(out, search_identity(SearchOptions(case=str(here / CASE.name), space=str(SPACE), trials=1)))
    _claim(out, search_identity(SearchOptions(case=str(there / CASE.name), space=str(SPACE), trials=1)))
    (there / CASE.name).write_text(CASE.read_text().replace("seed: 0", "seed: 7"))
    assert "seed: 7" in (there / CASE.name).read_text()
    with pytest.raises(ConfigError, match="holds another search"):
        _claim(out, search_identity(SearchOptions(case=str(there / CASE.name), space=str(SPACE), trials=1)))
    with pytest.raises(ConfigError, match="holds another search"):
        _claim(out, search_identity(SearchOptions(case=str(here / CASE.name), space=str(SPACE), trials=1, seed=1)))


def test_a_reduction_keeps_every_violation_of_the_trial():
    from tlsim.search.reduce import reduce_failure
    from tlsim.search.runner import still_violates

    trial = {"violations": ["amber_margin_m", "false_go_margin_s"]}
    assert still_violates({"violations": ["amber_margin_m", "false_go_margin_s", "red_margin_m"]}, trial)
    assert not still_violates({"violations": ["false_go_margin_s"]}, trial)

    # The T-junction study's trial 100: without its lateral offset only the false go remained,
    # so the offset stays; the departure speed is not needed.
    def episode(values):
        shown = ["false_go_margin_s"] + (["amber_margin_m"] if values["lat"] else [])
        r = {"violations": shown, "margin": None}
        return still_violates(r, trial), r

    values, steps = reduce_failure({"lat": 0.77, "speed": 15.6}, {"lat": 0.0, "speed": 13.9}, episode)
    assert values == {"lat": 0.77, "speed": 13.9}
    assert [s["still_fails"] for s in steps] == [False, True]
