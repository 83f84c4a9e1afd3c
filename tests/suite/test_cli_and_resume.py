"""The suite CLI: one-line errors, resume without redoing finished cases, skipped ViTLR cases."""

import json
import subprocess
import sys
from pathlib import Path

from tlsim.suite.runner import DEFAULT_CASES, SuiteOptions, run_suite


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "tlsim.suite", *args], capture_output=True, text=True, timeout=1800)


def test_bad_filter_is_one_line_error(tmp_path):
    proc = _cli("--filter", "colour:red", "--out", str(tmp_path))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert (
        proc.stderr.strip().startswith("error: ")
        and "colour" in proc.stderr
        and len(proc.stderr.strip().splitlines()) == 1
    )


def test_bad_case_file_is_one_line_error(tmp_path):
    (tmp_path / "c.yaml").write_text("name: c\nscene: cross4\nexpect: {}\nagnet: stop_line\n")
    proc = _cli("--cases", str(tmp_path), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "agnet" in proc.stderr and "c.yaml" in proc.stderr and "agent" in proc.stderr


def test_resume_and_skipped_models(tmp_path):
    cases = tmp_path / "cases"
    cases.mkdir()
    src = (DEFAULT_CASES / "cross4" / "red_oracle_agent.yaml").read_text()
    (cases / "a.yaml").write_text(src)
    # The ViTLR case is cut to its first 3 simulated seconds after the ego departs: this
    # test is about resuming; the full episode is test_cli's run of the same scenario.
    vit_src = (DEFAULT_CASES / "vitlr" / "vitlr3_onnx_cross4_red_arrival.yaml").read_text()
    assert "duration_s: 30" in vit_src
    (cases / "v.yaml").write_text(vit_src.replace("duration_s: 30", "duration_s: 3"))
    out = tmp_path / "out"
    first = run_suite(SuiteOptions(cases=str(cases), out=str(out), backend="inline", quiet=True))
    status = {r["name"]: r for r in first.results}
    assert first.ran == 2 and status["cross4_red_oracle_agent"]["status"] == "pass"
    vit = status["vitlr3_onnx_cross4_red_arrival"]
    if vit["status"] == "skipped":  # until models/vitlr3 has weights
        assert vit["reasons"][0].startswith("model not available")
    again = run_suite(SuiteOptions(cases=str(cases), out=str(out), backend="inline", quiet=True))
    assert again.ran == 0 and again.resumed == 2
    assert [r["status"] for r in again.results] == [r["status"] for r in first.results]
    # Editing a case invalidates its stored result.
    (cases / "a.yaml").write_text(src.replace("duration_s: 30", "duration_s: 29"))
    third = run_suite(SuiteOptions(cases=str(cases), out=str(out), backend="inline", quiet=True))
    assert third.ran == 1 and third.resumed == 1
    assert (
        json.loads((out / "results" / "cross4_red_oracle_agent.json").read_text())["digest"]
        != status["cross4_red_oracle_agent"]["digest"]
    )


def test_slowest_cases_are_dispatched_first():
    from tlsim.suite.case import load_cases
    from tlsim.suite.runner import estimated_cost

    cases = {c.name: c for c in load_cases(str(DEFAULT_CASES))}
    rknn, onnx = cases["vitlr3_rknn_cross4_red_arrival"], cases["vitlr3_onnx_cross4_red_arrival"]
    oracle, blind = cases["cross4_red_arrival"], cases["cross4_red_oracle_agent"]
    assert estimated_cost(rknn) > estimated_cost(onnx) > estimated_cost(oracle) > estimated_cost(blind)


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def test_workers_exit_when_the_suite_is_killed(tmp_path):
    import os
    import signal
    import time

    cases = tmp_path / "cases"
    cases.mkdir()
    (cases / "a.yaml").write_text((DEFAULT_CASES / "cross4" / "red_arrival.yaml").read_text())
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "tlsim.suite",
            "--cases",
            str(cases),
            "--out",
            str(tmp_path / "out"),
            "--workers",
            "1",
            "--no-video",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 120
        workers: list[int] = []
        while not workers and time.monotonic() < deadline:
            time.sleep(0.5)
            workers = [
                k
                for k in _children(proc.pid)
                if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes().replace(b"\0", b" ")
            ]
        assert workers, "the suite started no worker"
        time.sleep(3)  # let the worker run its initializer and start the case
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()

    def running(pid: int) -> bool:  # a zombie waiting for init to reap it has exited
        try:
            return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
        except OSError:
            return False

    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and any(running(w) for w in workers):
        time.sleep(0.5)
    alive = [w for w in workers if running(w)]
    for w in alive:  # leave nothing behind if the check fails
        os.kill(w, signal.SIGKILL)
    assert not alive, "a suite worker outlived its killed parent"
