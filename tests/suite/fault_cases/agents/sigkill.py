"""A planted fault for the suite's isolation tests: ``act`` SIGKILLs the process running the case.

With ``TLSIM_FAULT_ONCE`` naming a file, it kills only when that file does not exist yet (and
creates it first), so a retry of the case passes: a worker lost once.
"""

import os
import signal
from pathlib import Path

from tlsim.planning.stop_line import StopLinePlanner


class SigKill(StopLinePlanner):
    def act(self, obs) -> float:
        once = os.environ.get("TLSIM_FAULT_ONCE")
        if not once or not Path(once).exists():
            if once:
                Path(once).touch()
            os.kill(os.getpid(), signal.SIGKILL)
        return super().act(obs)


def make_agent(**kwargs):
    return SigKill(name="sigkill")
