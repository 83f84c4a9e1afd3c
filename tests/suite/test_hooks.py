"""The two hooks the suite added outside tlsim/suite: a fixed localization offset, and heads removed for the selector."""

from dataclasses import replace

import numpy as np
import pytest

from tlsim.ego.localization import Localizer
from tlsim.hdmap import HDMap
from tlsim.planning import load_agent
from tlsim.render.camera import Pose
from tlsim.scenes import load_scene
from tlsim.scenes.schema import LocalizationNoise
from tlsim.suite.scenario import SuiteLoop


def test_localization_offset_is_added_and_not_believed():
    noise = LocalizationNoise(offset_lat_m=1.0, offset_yaw_rad=0.0174533)
    loc = Localizer(noise, np.random.default_rng(0))
    errs = []
    for _ in range(300):
        loc.estimate(Pose(0.0, 0.0, 1.4, 0.0), 1 / 15)
        errs.append(loc.last_error.copy())
    mean = np.mean(errs, axis=0)
    assert mean[1] == pytest.approx(1.0, abs=0.35) and mean[2] == pytest.approx(0.01745, abs=0.006)
    assert np.allclose(loc.sigma, Localizer(LocalizationNoise(), np.random.default_rng(0)).sigma)
    # Without an offset nothing changes (same draws as before the hook).
    a, b = Localizer(LocalizationNoise(), np.random.default_rng(3)), Localizer(LocalizationNoise(), np.random.default_rng(3))
    assert a.estimate(Pose(1.0, 2.0, 1.4, 0.3), 0.1) == b.estimate(Pose(1.0, 2.0, 1.4, 0.3), 0.1)


def test_removed_signals_leave_the_selector_nothing_to_project():
    scene = load_scene("cross4")
    hdmap = HDMap.from_scene(scene)
    ego = replace(scene.spec.ego, depart_s=20.0)
    loop = SuiteLoop(scene, hdmap, load_agent("oracle"), None, seed=0, duration_s=2.0, ego=ego, removed_signals=("C",))
    loop.reset()
    try:
        assert loop.first_stop is not None and loop.first_stop.link.tls_id == "C"
        assert loop.first_stop.heads == ()
        rec = loop.step()
        assert rec.true_state is not None  # the judge and the true state still see the signal
    finally:
        loop.close()
    full = SuiteLoop(scene, hdmap, load_agent("oracle"), None, seed=0, duration_s=2.0, ego=ego)
    full.reset()
    try:
        assert len(full.first_stop.heads) >= 1
    finally:
        full.close()
