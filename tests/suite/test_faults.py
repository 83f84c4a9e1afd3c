"""Faults planted in real suite runs of three tiny cases: a hang, a worker that SIGKILLs itself, a healthy case.

Each is an agent file under fault_cases/agents/ driving the real loop (libsumo, truth perception).
"""

import importlib.util
import json
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from tlsim.suite import baseline as bl
from tlsim.suite.runner import SuiteOptions, run_suite

FAULTS = Path(__file__).parent / "fault_cases"
QUICK, HANG, KILL = "fault_quick_truth", "fault_sleeps_forever", "fault_sigkills_itself"


def _cases(tmp_path: Path, *names: str) -> Path:
    """A case folder holding the named fault cases (file stems) and the planted agents."""
    root = tmp_path / "cases"
    shutil.copytree(FAULTS / "agents", root / "agents")
    for stem in names:
        shutil.copy(FAULTS / f"{stem}.yaml", root / f"{stem}.yaml")
    return root


def _run(cases: Path, out: Path, **kw):
    kw.setdefault("workers", 2)
    return run_suite(SuiteOptions(cases=str(cases), out=str(out), video_on_failure=False, quiet=True, **kw))


def _by_name(outcome) -> dict:
    return {r["name"]: r for r in outcome.results}


def test_a_hang_and_a_dead_worker_are_errors_and_the_other_case_passes(tmp_path):
    cases, out = _cases(tmp_path, "quick", "sleeper", "killer"), tmp_path / "out"
    first = _run(cases, out)
    r = _by_name(first)
    assert r[QUICK]["status"] == "pass"
    assert r[HANG]["status"] == "error" and r[HANG]["cause"]["kind"] == "timeout"
    assert r[HANG]["cause"]["timeout_s"] == 15  # the case's own timeout_s
    assert "sleeping forever" in " ".join(r[HANG]["cause"]["log_tail"])  # the last lines it printed
    assert r[KILL]["status"] == "error" and r[KILL]["cause"] == {
        **r[KILL]["cause"],
        "kind": "signal",
        "signal": "SIGKILL",
    }
    assert first.exit_code == 1 and len(first.errors) == 2  # an error is never a pass
    suite = ET.parse(out / "junit.xml").getroot()
    assert suite.get("errors") == "2" and suite.get("failures") == "0"
    assert len(suite.findall("testcase/error")) == 2
    html = (out / "report.html").read_text()
    assert html.count("<tr class='error'>") == 2 and f"logs/{HANG}.log" in html
    assert html.count("<td>1 error</td>") == 2  # the matrix counts them as errors, not as skipped

    # Resume: nothing that finished is run again, errors included ...
    again = _run(cases, out)
    assert again.ran == 0 and again.resumed == 3
    # ... a case whose result is missing (an interrupted run) is the only one run ...
    (out / "results" / f"{QUICK}.json").unlink()
    missing = _run(cases, out)
    assert missing.ran == 1 and _by_name(missing)[QUICK]["status"] == "pass"
    # ... and --rerun-errors runs the errored cases, and only those.
    rerun = _run(cases, out, rerun_errors=True, case_timeout_s=8)
    assert rerun.ran == 2 and rerun.resumed == 1
    assert _by_name(rerun)[HANG]["cause"]["timeout_s"] == 8  # --case-timeout wins over the case's


def test_retries_rerun_errors_never_failures_and_a_pass_on_retry_is_flaky(tmp_path, monkeypatch):
    cases, out = _cases(tmp_path, "killer"), tmp_path / "out"
    failing = (
        (FAULTS / "quick.yaml")
        .read_text()
        .replace(QUICK, "fault_fails")
        .replace("red_violations: 0", "red_violations: 1")
    )
    (cases / "fails.yaml").write_text(failing)
    monkeypatch.setenv("TLSIM_FAULT_ONCE", str(tmp_path / "killed-once"))
    outcome = _run(cases, out, retries=2)
    r = _by_name(outcome)
    assert r["fault_fails"]["status"] == "fail" and "attempts" not in r["fault_fails"]  # a failure is not retried
    flaky = r[KILL]
    assert flaky["status"] == "flaky" and len(flaky["attempts"]) == 1
    assert flaky["attempts"][0]["cause"]["signal"] == "SIGKILL" and "attempt 2" in flaky["reasons"][0]
    # The gate: flaky is a regression unless the baseline already says flaky.
    assert any(line.startswith(f"REGRESSION {KILL}: flaky") for line in bl.regressions(outcome.results, {}))
    assert bl.regressions([flaky], {KILL: {"status": "flaky"}}) == []
    assert bl.regressions([flaky], {KILL: {"status": "pass"}}) != []


needs_ray = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None, reason="Ray is not installed (pip install -e '.[ray]')"
)


@needs_ray
def test_on_ray_a_killed_worker_is_retried_once_and_recorded_and_a_hang_times_out(tmp_path, monkeypatch):
    cases, out = _cases(tmp_path, "quick", "sleeper", "killer"), tmp_path / "out"
    monkeypatch.setenv("TLSIM_FAULT_ONCE", str(tmp_path / "killed-once"))
    first = _run(cases, out, backend="ray")
    r = _by_name(first)
    assert r[QUICK]["status"] == "pass"
    assert r[HANG]["status"] == "error" and r[HANG]["cause"]["kind"] == "timeout"
    # Retried without --retries: the first attempt's loss is kept, and the pass is flaky.
    assert r[KILL]["status"] == "flaky" and r[KILL]["attempts"][0]["cause"]["kind"] == "lost"
    assert "WorkerCrashedError" in r[KILL]["attempts"][0]["cause"]["detail"]
    # Resumed, nothing runs again (a missing result reruns alone: the local test shows it, as
    # resume happens before any backend starts).
    again = _run(cases, out, backend="ray")
    assert again.ran == 0 and again.resumed == 3


@needs_ray
def test_on_ray_a_worker_lost_twice_is_an_error(tmp_path):
    cases, out = _cases(tmp_path, "killer"), tmp_path / "out"
    r = _by_name(_run(cases, out, backend="ray", workers=1))[KILL]
    assert r["status"] == "error" and r["cause"]["kind"] == "lost" and len(r["attempts"]) == 1


@needs_ray
@pytest.mark.slow
def test_losing_the_ray_cluster_ends_the_run_with_one_line_and_keeps_what_finished(tmp_path):
    import time

    cases, out = _cases(tmp_path, "quick", "sleeper"), tmp_path / "out"
    raybin = str(Path(sys.executable).with_name("ray"))
    port = "6391"
    subprocess.run(
        [raybin, "start", "--head", "--port", port, "--num-cpus", "1", "--include-dashboard", "false"],
        check=True,
        capture_output=True,
        timeout=120,
    )
    try:
        suite = subprocess.Popen(
            [sys.executable, "-m", "tlsim.suite", "--cases", str(cases), "--out", str(out), "--no-video"]
            + ["--backend", "ray", "--ray-address", f"127.0.0.1:{port}", "--case-timeout", "600"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        deadline = time.monotonic() + 180
        while not (out / "results" / f"{QUICK}.json").exists() and time.monotonic() < deadline:
            time.sleep(1)
    finally:
        subprocess.run([raybin, "stop", "--force"], capture_output=True, timeout=120)
    _, err = suite.communicate(timeout=180)
    assert suite.returncode == 2
    last = err.strip().splitlines()[-1]
    assert last.startswith("error: lost the Ray cluster") and "resume" in last
    assert json.loads((out / "results" / f"{QUICK}.json").read_text())["status"] == "pass"
    resumed = _run(cases, out, backend="local", case_timeout_s=8)
    assert resumed.ran == 1 and resumed.resumed == 1


def test_repeat_names_the_unreproducible_case_and_its_first_differing_field(tmp_path):
    from tlsim.suite import repeat

    cases, out = _cases(tmp_path, "quick", "coin"), tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-m", "tlsim.suite", "--cases", str(cases), "--out", str(out), "--no-video", "--repeat", "2"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 1, proc.stderr[-2000:]
    lines = [ln for ln in proc.stdout.splitlines() if "UNREPRODUCIBLE" in ln]
    assert len(lines) == 1 and lines[0].startswith("UNREPRODUCIBLE fault_coin: ") and "(repeat 2)" in lines[0]
    rows = {r["name"]: r for r in json.loads((out / "repeat.json").read_text())["cases"]}
    assert rows[QUICK]["reproducible"] and not rows["fault_coin"]["reproducible"]
    # The field named is one where the two runs' results really differ.
    runs = [json.loads((out / f"repeat-{k}" / "results" / "fault_coin.json").read_text()) for k in (1, 2)]
    path, a, b = repeat.first_difference(repeat.comparable(runs[0]), repeat.comparable(runs[1]))
    assert path == rows["fault_coin"]["field"] and a != b
    # A documented reason turns it into a known case, which does not fail the check.
    known = repeat.compare([{"c": runs[0]}, {"c": runs[1]}], {"c": "its agent draws from the OS"})
    assert not known[0]["reproducible"] and known[0]["reason"]


def test_first_difference_walks_dicts_and_lists():
    from tlsim.suite.repeat import comparable, first_difference

    a = {"metrics": {"score": 0.5, "red": 0}, "events": [{"t_s": 1.0}, {"t_s": 2.0}], "wall_s": 3.0}
    b = {"metrics": {"score": 0.5, "red": 0}, "events": [{"t_s": 1.0}, {"t_s": 2.5}], "wall_s": 9.0}
    assert first_difference(comparable(a), comparable(a | {"wall_s": 1.0})) is None
    assert first_difference(comparable(a), comparable(b)) == ("events[1].t_s", 2.0, 2.5)
    assert first_difference({"x": [1]}, {"x": [1, 2]}) == ("x (length)", 1, 2)
