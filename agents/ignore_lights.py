"""Reference agent: IDM car following only, blind to signals. It must produce violations."""

from tlsim.planning.stop_line import StopLineParams, StopLinePlanner


def make_agent(**kwargs):
    return StopLinePlanner(StopLineParams(obey_signals=False, **kwargs), name="ignore_lights")
