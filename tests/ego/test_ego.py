import math

import numpy as np
import pytest

from tlsim.ego.localization import Localizer
from tlsim.ego.vehicle import EgoLimits, EgoVehicle
from tlsim.errors import TlsimError
from tlsim.hdmap import HDMap
from tlsim.render.camera import Pose
from tlsim.scenes import load_scene
from tlsim.scenes.schema import LocalizationNoise


@pytest.fixture(scope="module")
def cross4_map():
    return HDMap.from_scene(load_scene("cross4"))


def test_lane_keeping_through_a_turn_and_a_lane_change(cross4_map):
    path = cross4_map.route_lane_path("S_in_2", ["S_in", "N_out"])  # needs a lane change to go straight
    ego = EgoVehicle(cross4_map, path, 10.0, 10.0)
    worst = 0.0
    for _ in range(15 * 50):
        ego.step(0.5 if ego.speed_mps < 12 else 0.0, 1 / 15)
        x, y = ego.center_xy
        s = ego.path.project(x, y)
        px, py, _ = ego.path.pose_at(s)
        worst = max(worst, math.hypot(px - x, py - y))
        if ego.finished:
            break
    assert ego.front_xy[1] > 100 and ego.front_xy[0] == pytest.approx(4.8, abs=0.2)  # ended on N_out_1
    assert worst < 0.6


def test_limits_and_no_reverse(cross4_map):
    ego = EgoVehicle(cross4_map, ["S_in_1"], 20.0, 2.0, limits=EgoLimits(max_accel_mps2=3.0, max_decel_mps2=8.0))
    ego.step(50.0, 0.1)
    assert ego.accel_mps2 == 3.0
    for _ in range(20):
        ego.step(-50.0, 0.1)
    assert ego.speed_mps == 0.0 and ego.accel_mps2 <= 0
    with pytest.raises(TlsimError, match="non-finite"):
        ego.step(float("nan"), 0.1)


def test_localization_noise_statistics():
    noise = LocalizationNoise(
        long_std_m=0.3,
        lat_std_m=0.1,
        yaw_std_rad=0.002,
        pitch_std_rad=0.001,
        bias_long_m=0.5,
        bias_lat_m=0.2,
        bias_yaw_rad=0.003,
        bias_pitch_rad=0.001,
        bias_tau_s=2.0,
    )
    loc = Localizer(noise, np.random.default_rng(0))
    errs = []
    truth = Pose(10.0, 20.0, 0.0, 0.7)
    for _ in range(20000):
        loc.estimate(truth, 1 / 15)
        errs.append(loc.last_error.copy())
    errs = np.array(errs)
    assert errs.std(axis=0) == pytest.approx(loc.sigma, rel=0.15)
    lag = np.corrcoef(errs[:-15, 0], errs[15:, 0])[0, 1]  # 1 s apart: the bias is correlated
    assert lag > 0.4
    a, b = Localizer(noise, np.random.default_rng(5)), Localizer(noise, np.random.default_rng(5))
    assert a.estimate(truth, 0.1) == b.estimate(truth, 0.1)
