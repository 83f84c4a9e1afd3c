"""One vocabulary of perceptions and backends; the old names are aliases for one version."""

import pytest

from tlsim.errors import ConfigError
from tlsim.loop import names
from tlsim.loop.names import canonical_perception, check_backend, uses_backend, uses_camera


def test_current_names_pass_unchanged():
    for name in names.PERCEPTIONS + ("agents/my_recognizer.py",):
        assert canonical_perception(name, "cli") == name and canonical_perception(name, "env") == name


def test_old_names_depend_on_the_front_end(capsys):
    names._warned.clear()
    assert canonical_perception("oracle", "cli") == "gt-boxes"  # tlsim.run and suite cases: ground-truth boxes
    assert canonical_perception("oracle", "env") == "truth"  # the env: the true state, no camera
    assert canonical_perception("noisy-oracle", "env") == "noisy"
    assert canonical_perception("vitlr", "env") == "vitlr3"
    canonical_perception("oracle", "cli")  # once per process and source
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 4 and all("deprecated" in line and "v0.3" in line for line in err)


def test_unknown_names_are_config_errors():
    with pytest.raises(ConfigError, match="unknown perception 'radar'.*gt-boxes"):
        canonical_perception("radar")
    with pytest.raises(ConfigError, match="unknown backend 'tpu'"):
        check_backend("tpu")


def test_what_each_name_needs():
    assert [p for p in names.PERCEPTIONS if uses_camera(p)] == ["gt-boxes", "vitlr1", "vitlr3", "vitlr5"]
    assert uses_camera("mine.py") and not uses_backend("mine.py") and uses_backend("vitlr5")
    assert not uses_backend("gt-boxes") and not uses_backend("none")
