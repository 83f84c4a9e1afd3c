"""Reference agent: the stop-line planner fed the TRUE signal state (an upper bound for perception)."""

from tlsim.planning.stop_line import StopLineParams, StopLinePlanner


def make_agent(**kwargs):
    return StopLinePlanner(StopLineParams(**kwargs), name="oracle", wants_ground_truth=True)
