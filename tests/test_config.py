from dataclasses import dataclass, field
from typing import Literal, Optional

import pytest

from tlsim.config import from_dict, load_yaml
from tlsim.errors import ConfigError
from tlsim.fsutil import atomic_write_text


@dataclass(frozen=True)
class Inner:
    speed_mps: float = 1.0
    mode: Literal["a", "b"] = "a"


@dataclass(frozen=True)
class Outer:
    name: str
    inner: Inner = field(default_factory=Inner)
    items: tuple[Inner, ...] = ()
    limit: Optional[int] = None


def test_nested_values_convert():
    cfg = from_dict(Outer, {"name": "x", "inner": {"speed_mps": 3}, "items": [{"mode": "b"}], "limit": 4})
    assert cfg.inner.speed_mps == 3.0 and isinstance(cfg.inner.speed_mps, float)
    assert cfg.items == (Inner(mode="b"),)
    assert cfg.limit == 4


def test_unknown_key_names_key_and_file():
    with pytest.raises(ConfigError) as err:
        from_dict(Outer, {"name": "x", "inner": {"sped_mps": 3}}, source="scene.yaml")
    msg = str(err.value)
    assert "scene.yaml" in msg and "inner.sped_mps" in msg and "speed_mps" in msg


def test_missing_required_key():
    with pytest.raises(ConfigError, match="missing required key 'name'"):
        from_dict(Outer, {}, source="f.yaml")


@pytest.mark.parametrize(
    "data, fragment",
    [
        ({"name": 3}, "expected a string"),
        ({"name": "x", "inner": {"speed_mps": "fast"}}, "expected a number"),
        ({"name": "x", "inner": {"mode": "c"}}, "is not one of"),
        ({"name": "x", "limit": True}, "expected an integer"),
        ({"name": "x", "inner": {"speed_mps": float("nan")}}, "NaN"),
        ({"name": "x", "items": {"mode": "a"}}, "expected a list"),
    ],
)
def test_type_errors(data, fragment):
    with pytest.raises(ConfigError, match=fragment):
        from_dict(Outer, data, source="f.yaml")


def test_malformed_yaml_names_file_and_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\ninner: {speed_mps: 3\n")
    with pytest.raises(ConfigError) as err:
        load_yaml(path)
    assert "bad.yaml" in str(err.value) and "line" in str(err.value)
    assert "\n" not in str(err.value)


def test_atomic_write_replaces_whole_file(tmp_path):
    path = tmp_path / "sub" / "out.txt"
    atomic_write_text(path, "one")
    atomic_write_text(path, "two")
    assert path.read_text() == "two"
    assert [p.name for p in path.parent.iterdir()] == ["out.txt"]
