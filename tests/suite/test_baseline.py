"""The regression rule: pass -> fail, or a violation count going up (unless the case asks for violations)."""

from tlsim.suite.baseline import regressions


def _r(name, status, red=0, amber=0, expect=None):
    return {"name": name, "status": status, "reasons": ["why"], "expect": expect or {"red_violations": 0},
            "metrics": {"red_violations": red, "amber_violations": amber}}


def test_regression_rule():
    base = {"a": {"status": "pass", "red_violations": 0, "amber_violations": 0},
            "b": {"status": "fail", "red_violations": 1, "amber_violations": 0},
            "c": {"status": "pass", "red_violations": 1, "amber_violations": 0},
            "d": {"status": "pass", "red_violations": 0, "amber_violations": 0}}
    lines = regressions([_r("a", "fail", red=1), _r("b", "fail", red=2),
                         _r("c", "pass", red=3, expect={"red_violations": ">=1"}), _r("d", "skipped"), _r("new", "fail", red=5)], base)
    assert lines[0].startswith("REGRESSION a: passed in baseline, now fail")
    assert lines[1] == "REGRESSION b: red_violations 1 -> 2"
    assert len(lines) == 2
