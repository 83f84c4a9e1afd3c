"""The two hooks the suite added outside tlsim/suite: a fixed localization offset, and heads removed for the selector."""

import numpy as np
import pytest

from tlsim.ego.localization import Localizer
from tlsim.loop import EgoOverride, EpisodeSpec, build
from tlsim.render.camera import Pose
from tlsim.scenes.schema import LocalizationNoise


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
    a, b = (
        Localizer(LocalizationNoise(), np.random.default_rng(3)),
        Localizer(LocalizationNoise(), np.random.default_rng(3)),
    )
    assert a.estimate(Pose(1.0, 2.0, 1.4, 0.3), 0.1) == b.estimate(Pose(1.0, 2.0, 1.4, 0.3), 0.1)


def test_removed_signals_leave_the_selector_nothing_to_project():
    spec = EpisodeSpec(
        scene="cross4",
        agent="oracle",
        perception="none",
        seed=0,
        duration_s=2.0,
        ego=EgoOverride(depart_s=20.0),
        removed_signals=("C",),
    )
    loop = build(spec)
    loop.reset()
    try:
        assert loop.first_stop is not None and loop.first_stop.link.tls_id == "C"
        assert loop.first_stop.heads == ()
        rec = loop.step()
        assert rec.true_state is not None  # the judge and the true state still see the signal
        assert rec.loc_error is not None and rec.loc_error.shape == (4,)  # evidence for localization checks
    finally:
        loop.close()
    full = build(
        EpisodeSpec(
            scene="cross4", agent="oracle", perception="none", seed=0, duration_s=2.0, ego=EgoOverride(depart_s=20.0)
        )
    )
    full.reset()
    try:
        assert len(full.first_stop.heads) >= 1
    finally:
        full.close()
