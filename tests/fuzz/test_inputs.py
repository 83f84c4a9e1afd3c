"""Hostile input, generated (hypothesis): every loader either accepts it or raises a named TlsimError.

Random keys, wrong types, huge and non-finite numbers and unicode in scene.yaml, suite case YAML,
the env's config= and tlsim.run's arguments. No example may escape as another exception type
(a traceback for the user) or hang.
"""

import copy
import math
import shutil
from pathlib import Path

import gymnasium as gym
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import tlsim  # noqa: F401  (registers the env)
from tlsim.errors import TlsimError
from tlsim.scenes import load_scene, scenes_dir
from tlsim.suite.case import load_case

ROOT = Path(__file__).resolve().parents[2]
CASE = ROOT / "tests" / "regression" / "cross4" / "red_arrival.yaml"

FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])

# Leaves a user might type by mistake, or an attacker on purpose.
leaves = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["../../etc/passwd", "cross4", "🚦", "1e308", "-0", "", "nan"]),
)
values = st.recursive(
    leaves,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=6,
)


def mutate(data: dict, draw) -> dict:
    """``data`` with one key's value replaced at some depth, or a new key added."""
    out = copy.deepcopy(data)
    node = out
    for _ in range(draw(st.integers(0, 2))):
        dicts = [k for k, v in node.items() if isinstance(v, dict) and v]
        if not dicts:
            break
        node = node[draw(st.sampled_from(sorted(dicts)))]
    if draw(st.booleans()) and node:
        key = draw(st.sampled_from(sorted(node)))
    else:
        key = draw(st.text(min_size=1, max_size=10))
    node[key] = draw(values)
    return out


@FUZZ
@given(st.data())
def test_case_yaml(tmp_path_factory, data):
    base = yaml.safe_load(CASE.read_text())
    case = tmp_path_factory.mktemp("case") / "case.yaml"
    case.write_text(yaml.safe_dump(mutate(base, data.draw), allow_unicode=True))
    try:
        load_case(case)
    except TlsimError:
        pass


@pytest.fixture(scope="module")
def scene_copy(tmp_path_factory):
    folder = tmp_path_factory.mktemp("scene") / "cross4"
    shutil.copytree(scenes_dir() / "cross4", folder)
    return folder


@FUZZ
@given(st.data())
def test_scene_yaml(scene_copy, data):
    base = yaml.safe_load((scenes_dir() / "cross4" / "scene.yaml").read_text())
    (scene_copy / "scene.yaml").write_text(yaml.safe_dump(mutate(base, data.draw), allow_unicode=True))
    try:
        load_scene(str(scene_copy))
    except TlsimError:
        pass


@FUZZ
@given(st.data())
def test_env_config(data):
    from tlsim.envs.traffic_light import TrafficLightEnv

    config = mutate(TrafficLightEnv.default_config(), data.draw)
    try:
        env = gym.make("tlsim/TrafficLight-v0", config=config)
    except TlsimError:
        return
    env.close()


@FUZZ
@given(
    seed=st.one_of(st.integers(max_value=-1), st.text(max_size=8).map(lambda t: "s" + t)),
    duration=st.one_of(
        st.floats(max_value=0.0), st.just(math.nan), st.just(math.inf), st.text(max_size=6).map(lambda t: "d" + t)
    ),
    scene=st.text(min_size=1, max_size=10),
)
def test_run_arguments(capsys, seed, duration, scene):
    """Bad values for --seed, --duration and --scene (never a valid one: that would run an episode):
    exit 2 with one line (argparse's own usage error for a non-number is exit 2 too), no traceback."""
    from tlsim.run import main

    for argv in (["--seed", str(seed)], ["--duration", str(duration)], ["--scene", "missing-" + scene]):
        with pytest.raises(SystemExit) if not _parses(argv) else _no_raise():
            code = main([*argv, "--perception", "truth", "--no-video", "--out", "/tmp/tlsim-fuzz-run"])
            assert code == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert err and "Traceback" not in "\n".join(err)


def _parses(argv) -> bool:
    from tlsim.run import build_parser

    try:
        build_parser().parse_args(argv)
    except SystemExit:
        return False
    return True


class _no_raise:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
