"""tlsim's pytest plugin, used the way a planner team uses it in its own test file."""

import pytest

from tlsim.errors import ConfigError
from tlsim.signals import SignalState


class CautiousPlanner:
    """A team's own planner: cruise at the limit, stop at the line unless the light is green."""

    name = "cautious"
    wants_ground_truth = False

    def reset(self):
        pass

    def act(self, obs):
        cruise = min(2.0, obs.speed_limit_mps - obs.speed_mps)
        if obs.leader_gap_m is not None and obs.leader_gap_m < 8.0 + 1.5 * obs.speed_mps:
            return -3.0
        if obs.signal_state == SignalState.GREEN or obs.stop_distance_m is None or obs.stop_distance_m < -1.0:
            return cruise
        room = obs.stop_distance_m - 1.0
        if room <= 0.5:
            return -6.0 if obs.speed_mps > 0.1 else 0.0
        needed = obs.speed_mps**2 / (2.0 * room)
        return -min(6.0, needed) if needed > 1.0 else cruise


def test_my_planner_stops_at_a_red_arrow(tlsim_case):
    run = tlsim_case("cross4_arrow_red_turning_ego", agent=CautiousPlanner())
    assert run.red_violations == 0 and run.collisions == 0
    assert run.stopped_correctly >= 1 and run.passed
    assert (run.folder / "profile.png").is_file()


def test_unknown_case_names_the_closest(tlsim_case):
    with pytest.raises(ConfigError, match="did you mean 'cross4_red_arrival'"):
        tlsim_case("cross4_red_arival", agent="stop_line")
