"""The fast subset (``make test``) holds the committed baseline and writes complete reports."""

import json
import xml.etree.ElementTree as ET

from tlsim.suite import baseline as bl
from tlsim.suite.report import broken_links
from tlsim.suite.runner import DEFAULT_CASES, SuiteOptions, run_suite
from tlsim.suite.worker import comparable

BASELINE = DEFAULT_CASES / "baseline.json"


def test_fast_subset_has_no_regression(fast_run):
    _out, outcome = fast_run
    assert outcome.results, "the fast subset is empty"
    assert outcome.regressions == [], "\n".join(outcome.regressions)
    base = bl.load_baseline(BASELINE)
    for r in outcome.results:
        assert r["name"] in base, f"{r['name']} is not in {BASELINE}: run make suite with --update-baseline"
        assert r["status"] == base[r["name"]]["status"], (r["name"], r.get("reasons"))


def test_stop_line_runs_no_red_on_nominal_cases(fast_run):
    _out, outcome = fast_run
    nominal = [r for r in outcome.results if r["agent"] == "stop_line" and r["group"] == "nominal"]
    assert nominal
    assert sum(r["metrics"]["red_violations"] for r in nominal) == 0


def test_results_reports_and_artifacts(fast_run):
    out, outcome = fast_run
    for r in outcome.results:
        saved = json.loads((out / "results" / f"{r['name']}.json").read_text())
        assert saved["status"] == r["status"]
        assert (out / r["artifacts"]["profile"]).is_file()
        assert (out / r["artifacts"]["thumbnail"]).is_file()
        assert all(c["ok"] for c in r["checks"].values()), (r["name"], r["checks"])
    suite = ET.parse(out / "junit.xml").getroot()
    assert int(suite.get("tests")) == len(outcome.results)
    md = (out / "report.md").read_text()
    assert "## Matrix" in md and "## Cases" in md
    assert broken_links(out / "report.html") == []


def test_pipelined_and_sequential_loops_give_the_same_results(fast_run, tmp_path):
    """The fast subset ran pipelined (render and ViTLR in worker processes); sequentially it is identical.

    Its shortest camera case (ground-truth boxes) reruns sequentially through the suite: this
    checks the suite's ``pipeline`` option end to end; tests/loop/test_workers.py compares the two
    loops' reports and detections for ground-truth boxes and ViTLR already, and the whole subset
    again would double this module's minutes.
    """
    _out, outcome = fast_run
    sequential = run_suite(
        SuiteOptions(
            filter="fast and name:cross4_yellow_inside_dilemma",
            workers=1,
            out=str(tmp_path / "sequential"),
            pipeline="off",
            video_on_failure=False,
            quiet=True,
        )
    )
    assert len(sequential.results) == 1
    pipelined = {r["name"]: r for r in outcome.results}
    for r in sequential.results:
        # Artifacts aside: the pipelined run also recorded videos of failures.
        same = {k: v for k, v in comparable(r).items() if k != "artifacts"}
        assert same == {k: v for k, v in comparable(pipelined[r["name"]]).items() if k != "artifacts"}, r["name"]
