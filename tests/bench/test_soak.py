"""bench soak: back-to-back env episodes, sampled after each; nothing is left after close()."""

import subprocess
import sys

from tlsim.bench.soak import bench_soak, by_role, slope


def test_slope_is_the_least_squares_gradient():
    assert slope([1.0]) is None
    assert slope([10.0, 12.0, 14.0, 16.0]) == 2.0
    assert slope([5.0, 5.0, 5.0]) == 0.0


def test_a_short_soak_samples_every_episode_and_leaves_nothing_behind():
    # A child that was there before the soak (a test runner's) is not the soak's to count.
    elder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
    try:
        result = bench_soak(minutes=0.0, config={"perception": "noisy", "time_limit_s": 4.0}, seed=3)
    finally:
        elder.kill()
        elder.wait()
    assert result["episodes"] >= 2 and len(result["per_episode"]) == result["episodes"]
    assert all(t["tree_rss_mib"] >= t["rss_mib"] > 0 for t in result["per_episode"])
    assert result["rss_slope_mib_per_episode"] is not None
    assert result["fd_growth"] == 0 and result["shm_left_after_close"] == 0
    assert result["children_left_after_close"] == 0


def test_worker_figures_follow_a_role_across_replaced_processes():
    trace = [
        {"children_rss_mib": {"render-10": 400.0, "recognize-11": 600.0}},
        {"children_rss_mib": {"render-10": 410.0, "recognize-11": 600.0}},
        {"children_rss_mib": {"render-20": 401.0, "recognize-21": 598.0, "sumo-30": 50.0}},
    ]
    out = by_role(trace)
    assert out["render"] == {
        "first_mib": 400.0,
        "peak_mib": 410.0,
        "last_mib": 401.0,
        "peak_growth_pct": 2.5,
        "replaced": 1,
    }
    assert out["recognize"]["peak_growth_pct"] == 0.0 and out["recognize"]["replaced"] == 1
    assert set(out) == {"render", "recognize"}
