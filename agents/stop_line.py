"""Reference agent: the rule-based stop-line planner on the perceived ego-lane state."""

from tlsim.planning.stop_line import StopLineParams, StopLinePlanner


def make_agent(**kwargs):
    return StopLinePlanner(StopLineParams(**kwargs), name="stop_line")
