"""Case files load strictly; expectations and filters parse; every committed case is valid."""

import pytest

from tlsim.errors import ConfigError
from tlsim.suite.case import check_expectation, load_case, load_cases, parse_expectation
from tlsim.suite.runner import DEFAULT_CASES
from tlsim.suite.select import compile_filter

MINIMAL = "name: c1\nscene: cross4\nexpect: {red_violations: 0}\n"


def test_committed_catalogue():
    cases = load_cases(DEFAULT_CASES)
    assert len(cases) >= 40
    scenes = {c.spec.scene for c in cases}
    assert {"cross4", "tjunction", "corridor", "netgenerate:grid3"} <= scenes
    assert len({s for s in scenes if s.startswith("game:")}) >= 2
    groups = {c.spec.group for c in cases}
    assert {"nominal", "neighbour", "occlusion", "lighting", "localization", "edge"} <= groups
    backends = {(c.spec.perception, c.spec.backend) for c in cases}
    assert {("vitlr3", "onnx"), ("vitlr3", "rknn"), ("vitlr3", "int8")} <= backends
    # Every ViTLR case runs on int8, except the backend pairs (the same scenario on rknn and onnx).
    vitlr = [c.spec for c in cases if c.spec.perception.startswith("vitlr")]
    assert all(s.backend == "int8" for s in vitlr if f"_{s.backend}_" not in s.name)
    names = {s.name for s in vitlr}
    for s in vitlr:
        if s.backend == "rknn":
            assert s.name.replace("_rknn_", "_int8_") in names, f"{s.name} has no int8 twin"
    # The fast subset: gt-boxes/no-camera cases plus one ViTLR-3 case on the released int8 backend
    # (its rknn twin is in make suite; tests/deploy runs the real rknn-toolkit2 build and simulator).
    fast = [c.spec for c in cases if c.spec.fast]
    assert [(s.perception, s.backend) for s in fast if s.perception.startswith("vitlr")] == [("vitlr3", "int8")]


def test_unknown_key_names_key_file_and_closest(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(MINIMAL + "exercizes: {arrival: red}\n")
    with pytest.raises(ConfigError) as err:
        load_case(p)
    msg = str(err.value)
    assert "exercizes" in msg and "c.yaml" in msg and "did you mean 'exercises'" in msg


def test_unknown_nested_key(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text(MINIMAL + "conditions: {localization_noise: {offset_lat: 1.0}}\n")
    with pytest.raises(ConfigError, match="offset_lat_m"):
        load_case(p)


def test_unknown_metric_in_expect(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("name: c1\nscene: cross4\nexpect: {red_violation: 0}\n")
    with pytest.raises(ConfigError, match="red_violations"):
        load_case(p)


def test_duplicate_names(tmp_path):
    (tmp_path / "a.yaml").write_text(MINIMAL)
    (tmp_path / "b.yaml").write_text(MINIMAL)
    with pytest.raises(ConfigError, match="also used"):
        load_cases(tmp_path)


@pytest.mark.parametrize(
    "text,value,ok",
    [
        (0, 0, True),
        (0, 1, False),
        (">=1", 1, True),
        (">=1", 0, False),
        ("<2", 1, True),
        ("!=0", 0, False),
        ("== 3", 3, True),
    ],
)
def test_expectations(text, value, ok):
    assert check_expectation(value, text) is ok


def test_bad_expectation():
    with pytest.raises(ValueError):
        parse_expectation("lots")


class _Spec:
    def __init__(
        self,
        name,
        tags=(),
        fast=False,
        perception="gt-boxes",
        group="nominal",
        scene="cross4",
        agent="stop_line",
        backend="rknn",
    ):
        self.name, self.tags, self.fast, self.perception, self.group = name, tags, fast, perception, group
        self.scene, self.agent, self.backend = scene, agent, backend


def test_filter_language():
    a = _Spec("cross4_red_arrival", ("timing",), fast=True)
    b = _Spec("vitlr3_onnx_x", ("vitlr",), perception="vitlr3", group="lighting")
    f = compile_filter("fast and (perception:gt-boxes or perception:none)")
    assert f(a) and not f(b)
    assert compile_filter("not tag:vitlr")(a) and not compile_filter("not tag:vitlr")(b)
    assert compile_filter("name:cross4_*")(a) and compile_filter("red")(a) and compile_filter("")(b)
    assert compile_filter("group:lighting or timing")(a) and compile_filter("group:lighting or timing")(b)
    with pytest.raises(ConfigError, match="unknown key"):
        compile_filter("colour:red")
    with pytest.raises(ConfigError):
        compile_filter("fast and")
