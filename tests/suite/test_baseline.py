"""The regression rule: pass -> fail, or a violation count going up (unless the case asks for violations)."""

from tlsim.suite.baseline import regressions


def _r(name, status, red=0, amber=0, expect=None):
    return {
        "name": name,
        "status": status,
        "reasons": ["why"],
        "expect": expect or {"red_violations": 0},
        "metrics": {"red_violations": red, "amber_violations": amber},
    }


def test_regression_rule():
    base = {
        "a": {"status": "pass", "red_violations": 0, "amber_violations": 0},
        "b": {"status": "fail", "red_violations": 1, "amber_violations": 0},
        "c": {"status": "pass", "red_violations": 1, "amber_violations": 0},
        "d": {"status": "pass", "red_violations": 0, "amber_violations": 0},
    }
    lines = regressions(
        [
            _r("a", "fail", red=1),
            _r("b", "fail", red=2),
            _r("c", "pass", red=3, expect={"red_violations": ">=1"}),
            _r("d", "skipped"),
            _r("new", "fail", red=5),
        ],
        base,
    )
    assert lines[0].startswith("REGRESSION a: passed in baseline, now fail")
    assert lines[1] == "REGRESSION b: red_violations 1 -> 2"
    assert len(lines) == 2


def test_committed_baseline_covers_every_case_and_holds_the_claims():
    """The committed baseline (a full ``make suite`` run) against the issue's claims.

    * every case has a run entry (no skips: the models are committed);
    * ViTLR-3 with ``stop_line`` runs no red on any nominal case (clear day, no occluder);
    * ViTLR-3 is no worse than ViTLR-1 in every condition group: on the cases both ran, no more
      failures and no more red or amber violations.
    """
    from collections import defaultdict

    from tlsim.suite.baseline import load_baseline
    from tlsim.suite.case import load_cases
    from tlsim.suite.runner import DEFAULT_CASES

    base = load_baseline(DEFAULT_CASES / "baseline.json")
    cases = {c.spec.name: c.spec for c in load_cases(DEFAULT_CASES)}
    assert set(cases) <= set(base), f"no baseline entry for {sorted(set(cases) - set(base))}"
    assert not [n for n in cases if base[n]["status"] == "skipped"]
    nominal_v3 = [
        n for n, s in cases.items() if s.perception == "vitlr3" and s.agent == "stop_line" and s.group == "nominal"
    ]
    assert nominal_v3 and all(base[n]["red_violations"] == 0 for n in nominal_v3)
    tally = defaultdict(lambda: {"vitlr1": [0, 0, 0], "vitlr3": [0, 0, 0]})
    pairs = [(n, "vitlr1" + n[len("vitlr3") :]) for n in cases if n.startswith("vitlr3_")]
    for n3, n1 in (p for p in pairs if p[1] in cases):
        for name, perception in ((n3, "vitlr3"), (n1, "vitlr1")):
            b, t = base[name], tally[cases[name].group][perception]
            t[0] += b["status"] != "pass"
            t[1] += b["red_violations"]
            t[2] += b["amber_violations"]
    assert len(tally) >= 4
    for group, t in tally.items():
        assert all(v3 <= v1 for v3, v1 in zip(t["vitlr3"], t["vitlr1"])), (group, t)


#: Open failures the released-stack searches found: on cross4 3-4 false-go frames at a yellow onset
#: 85-105 m out (docs/experiments.md 14.9); on the T-junction a yellow shown 0.5 s late 30 m out,
#: beside the red left arrow, then an amber crossing (14.10; the third, t0179, crosses without a
#: false-go frame in the suite). Their cases expect none and fail until the stack is fixed.
KNOWN_FALSE_GOES = {f"found_vitlr3_int8_cross4_red_arrival_tpe0_t{n}" for n in ("0153", "0166", "0193")} | {
    f"found_vitlr3_tjunction_red_arrival_tpe0_t{n}" for n in ("0100", "0101")
}


def test_committed_baseline_claims_no_false_go_and_no_red_for_vitlr3_stop_line():
    """Every ViTLR-3 + stop_line case of the committed baseline, in every condition group, ran no
    red, and showed no false-go frame but in the known open failures (issue 34: the unscripted
    seeds included)."""
    from tlsim.suite.baseline import load_baseline
    from tlsim.suite.case import GROUPS, load_cases
    from tlsim.suite.runner import DEFAULT_CASES

    base = load_baseline(DEFAULT_CASES / "baseline.json")
    v3 = [c.spec for c in load_cases(DEFAULT_CASES) if c.spec.perception == "vitlr3" and c.spec.agent == "stop_line"]
    assert {s.group for s in v3} >= {"nominal", "occlusion", "lighting", "localization"} and set(GROUPS)
    assert any(s.name == "falsego_onnx_cross4_seed105" for s in v3)
    for s in v3:
        entry = base[s.name]
        assert entry["red_violations"] == 0, (s.name, entry)
        if s.name in KNOWN_FALSE_GOES:
            assert entry["status"] == "fail" and entry["false_go_frames"] > 0, (s.name, entry)
        else:
            assert entry["false_go_frames"] == 0, (s.name, entry)
