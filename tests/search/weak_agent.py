"""A planted weak stack for the search's tests: it takes YELLOW for GREEN and brakes at most 2 m/s^2.

Loaded by path from a case (``agent: ../weak_agent.py``). Otherwise it is ``stop_line``.
"""

from dataclasses import replace

from tlsim.planning.stop_line import StopLineParams, StopLinePlanner
from tlsim.signals import SignalState

MAX_BRAKE_MPS2 = 2.0


class WeakStack:
    name = "weak_stack"
    wants_ground_truth = False

    def __init__(self) -> None:
        self.inner = StopLinePlanner(StopLineParams(b_comf_mps2=MAX_BRAKE_MPS2, b_max_mps2=MAX_BRAKE_MPS2))

    def reset(self) -> None:
        self.inner.reset()

    def act(self, obs) -> float:
        if obs.signal_state == SignalState.YELLOW:
            obs = replace(obs, signal_state=SignalState.GREEN)
        return max(self.inner.act(obs), -MAX_BRAKE_MPS2)


def make_agent(**kwargs):
    return WeakStack()
