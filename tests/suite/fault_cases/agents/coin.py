"""A planted fault for the reproducibility check: it brakes by an amount drawn from the OS's entropy,
so no two runs of a case driven by it agree."""

import os
import random

from tlsim.planning.stop_line import StopLinePlanner


class Coin(StopLinePlanner):
    def __init__(self) -> None:
        super().__init__(name="coin")
        self.rng = random.Random(os.urandom(16))

    def act(self, obs) -> float:
        return super().act(obs) - self.rng.uniform(0.0, 2.0)


def make_agent(**kwargs):
    return Coin()
