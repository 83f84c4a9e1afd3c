"""``python -m tlsim.bench loop``'s summary lines print the selector's accuracy by distance (hand-built result)."""

from tlsim.bench.loop import summary_lines


def _figures(rtf, accs):
    return {"realtime_factor": rtf, "peak_rss_mb": 900.0, "selector_accuracy_by_distance": accs}


def test_summary_lines_print_the_distance_bins():
    accs = {"0-50": 1.0, "50-100": 0.95, "100-150": 0.5, "150-200": None}
    result = {
        "runs": [
            {
                "config": "gt-boxes",
                "pipelined": _figures(2.0, accs),
                "sequential": _figures(1.0, accs),
                "pipelined_over_sequential": 2.0,
                "reports_identical": True,
            },
            {"config": "none", "sequential": _figures(20.0, {k: None for k in accs})},
            {"config": "rknn", "unavailable": "no model"},
        ]
    }
    lines = summary_lines(result)
    assert lines[0].startswith(" gt-boxes: pipelined 2.00x, sequential 1.00x")
    assert lines[1].endswith(
        "selector accuracy by distance: 0-50 m 1.000, 50-100 m 0.950, 100-150 m 0.500, 150-200 m -"
    )
    assert lines[3].endswith("0-50 m -, 50-100 m -, 100-150 m -, 150-200 m -")
    assert lines[4] == "     rknn: unavailable (no model)"
