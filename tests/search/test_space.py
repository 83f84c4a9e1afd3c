"""The search space file and how a trial's values become a case."""

import pytest

from tlsim.errors import ConfigError
from tlsim.search.space import apply, get_path, load_space, nominal, set_path
from tlsim.search.trial import trial_case


def write(tmp_path, text):
    path = tmp_path / "space.yaml"
    path.write_text(text)
    return path


def test_a_space_parses_every_kind(tmp_path):
    space = load_space(
        write(
            tmp_path,
            "objective: amber_margin_m\nparameters:\n"
            "  ego.depart_s: {range: [0, 60]}\n  seed: {int: [0, 9]}\n"
            "  conditions.preset: {choice: [day, night]}\n  traffic_scale: {range: [0.1, 2], log: true}\n",
        )
    )
    assert space.objective == "amber_margin_m"
    kinds = {p.path: p.kind for p in space.parameters}
    assert kinds == {"ego.depart_s": "float", "seed": "int", "conditions.preset": "choice", "traffic_scale": "float"}


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("objective: red_margin\nparameters: {seed: {int: [0, 1]}}", "did you mean 'red_margin_m'"),
        ("parameters: {ego.depart_s: {range: [5, 1]}}", "lo < hi"),
        ("parameters: {ego.depart_s: {between: [1, 5]}}", "one of range, int or choice"),
        ("parameters: {traffic_scale: {range: [0, 2], log: true}}", "log scale needs lo > 0"),
        ("objective: red_margin_m", "no parameters"),
        ("objektive: red_margin_m\nparameters: {seed: {int: [0, 1]}}", "unknown key"),
    ],
)
def test_bad_spaces_name_the_problem(tmp_path, text, fragment):
    with pytest.raises(ConfigError, match=fragment.replace("(", r"\(")):
        load_space(write(tmp_path, text))


def test_paths_set_and_read_nested_values_without_touching_the_original():
    case = {"ego": {"depart_s": 20.0}, "occluders": [{"kind": "tree", "pos_m": 200}]}
    out = apply(case, {"ego.depart_speed_mps": 9.0, "occluders.0.pos_m": 150, "conditions.ev_offset": -1.0})
    assert out["ego"] == {"depart_s": 20.0, "depart_speed_mps": 9.0} and out["occluders"][0]["pos_m"] == 150
    assert out["conditions"] == {"ev_offset": -1.0} and case["occluders"][0]["pos_m"] == 200
    assert get_path(out, "occluders.0.kind") == "tree" and get_path(out, "leader.gap_m") is None
    assert "depart_s" not in set_path(out, "ego.depart_s", None)["ego"]  # back to "unset"
    with pytest.raises(ConfigError, match="no item 3"):
        set_path(case, "occluders.3.pos_m", 1.0)


def test_nominal_values_come_from_the_case(tmp_path):
    space = load_space(write(tmp_path, "parameters: {ego.depart_s: {range: [0, 60]}, leader.gap_m: {range: [5, 40]}}"))
    assert nominal({"ego": {"depart_s": 20.0}}, space) == {"ego.depart_s": 20.0, "leader.gap_m": None}


def test_a_trial_case_is_validated_and_keeps_relative_paths():
    from pathlib import Path

    path = Path(__file__).parent / "cases" / "cross4_weak_stack.yaml"
    case = trial_case(str(path), {"ego.depart_s": 13.0, "leader.behaviour": "stops_hard"}, "t1")
    assert case.spec.ego.depart_s == 13.0 and case.spec.leader.behaviour == "stops_hard"
    assert case.resolve(case.spec.agent).name == "weak_agent.py" and case.resolve(case.spec.agent).is_file()
    with pytest.raises(ConfigError, match="leader.behaviour: 'tailgates' is not one of"):
        trial_case(str(path), {"leader.behaviour": "tailgates"}, "t2")
