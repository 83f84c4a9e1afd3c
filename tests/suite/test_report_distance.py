"""The selector's accuracy by distance reaches the case metrics, report.md and report.html (hand-built results)."""

from tlsim.suite.report import BY_DISTANCE_HEADER, write_html, write_markdown
from tlsim.suite.worker import accuracy_by_distance

META = {"counts": "2 cases", "wall_s": 1.0, "backend": "local", "baseline": None}


def _result(name, by_distance):
    metrics = {"selector_accuracy": 0.9, "false_go_frames": 0}
    if by_distance is not None:
        metrics["selector_accuracy_by_distance"] = by_distance
    return {"name": name, "status": "pass", "agent": "stop_line", "perception": "gt-boxes", "metrics": metrics}


def test_case_metrics_take_the_bins_accuracies():
    selector = {
        "by_distance": {
            "0-50": {"frames": 4, "correct": 4, "wrong": 0, "unknown": 0, "accuracy": 1.0},
            "150-200": {"frames": 0, "correct": 0, "wrong": 0, "unknown": 0, "accuracy": None},
        }
    }
    assert accuracy_by_distance(selector) == {"0-50": 1.0, "150-200": None}
    assert accuracy_by_distance({}) == {}  # a summary from before the bins


def test_reports_show_accuracy_by_distance(tmp_path):
    results = [
        _result("binned", {"0-50": 0.981, "50-100": 0.9, "100-150": 0.5, "150-200": None}),
        _result("older", None),  # a resumed result written before the bins: shown as "-"
    ]
    write_markdown(tmp_path / "report.md", results, [], META)
    md = (tmp_path / "report.md").read_text()
    assert BY_DISTANCE_HEADER in md and "0-50/50-100/100-150/150-200 m" in BY_DISTANCE_HEADER
    rows = {line.split(" | ")[0].lstrip("| "): line for line in md.splitlines() if line.startswith("| ")}
    assert "| 0.98/0.90/0.50/- |" in rows["binned"]
    assert "| 0.900 | - |" in rows["older"]
    header = next(line for line in md.splitlines() if line.startswith("| case |"))
    assert header.count("|") == rows["binned"].count("|")
    write_html(tmp_path / "report.html", tmp_path, results, [], META)
    page = (tmp_path / "report.html").read_text()
    assert "selector acc. by distance" in page and "<td>0.98/0.90/0.50/-</td>" in page
