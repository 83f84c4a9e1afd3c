"""Where cases run: ``local`` (isolated spawned workers, :mod:`tlsim.suite.pool`), ``ray`` (a Ray
cluster, :mod:`tlsim.suite.ray_backend`) or ``inline``.

Both call :func:`tlsim.suite.worker.run_case_file` once per case in a separate worker process
(libsumo allows one simulation per process; a worker runs its cases one after another) and hand
each result to ``on_result`` in the parent as soon as it arrives, so results are written case
by case. The worker is the same function on both backends, so the results are identical.
"""

from __future__ import annotations

from typing import Callable, Sequence

from tlsim.suite import pool, worker
from tlsim.suite.jobs import Job
from tlsim.suite.ray_backend import ray_session, run_ray

__all__ = ["run_inline", "run_local", "run_ray", "ray_session"]

OnResult = Callable[[dict], None]


def run_inline(jobs: Sequence[Job], out: str, on_result: OnResult, options: tuple = ()) -> None:
    """Run ``jobs`` one after another in this process (for debugging and for tests that patch code).

    No isolation and no timeout: a hung case hangs the run. ``options``: the trailing arguments of
    :func:`tlsim.suite.worker.run_case_file` (video on failure, pipeline, agent file).
    """
    for job in jobs:
        on_result(worker.run_case_file(job.path, out, *options))


def run_local(jobs: Sequence[Job], out: str, workers: int, on_result: OnResult, options: tuple = ()) -> None:
    """Run ``jobs`` in ``workers`` spawned, isolated processes, each case within its wall-clock
    limit (:mod:`tlsim.suite.pool`)."""
    pool.run_jobs(jobs, out, workers, on_result, options)
