"""A planted fault for the suite's isolation tests: ``act`` never returns (a hung case)."""

import time

from tlsim.planning.stop_line import StopLinePlanner


class Sleeper(StopLinePlanner):
    def act(self, obs) -> float:
        print("sleeper: act() called; sleeping forever", flush=True)
        while True:
            time.sleep(3600)


def make_agent(**kwargs):
    return Sleeper(name="sleeper")
