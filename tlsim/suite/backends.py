"""Where cases run: ``local`` (a spawn-context process pool), ``ray`` (a Ray cluster) or ``inline``.

Both call :func:`tlsim.suite.worker.run_case_file` once per case in a separate worker process
(libsumo allows one simulation per process; a worker runs its cases one after another) and hand
each result to ``on_result`` in the parent as soon as it arrives, so results are written case
by case. The worker is the same function on both backends, so the results are identical.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Callable, Optional, Sequence

from tlsim.errors import TlsimError
from tlsim.suite import worker

OnResult = Callable[[dict], None]


def _crash_result(case_path: str, name: str, why: str) -> dict:
    return {"name": name, "file": case_path, "status": "error", "reasons": [why], "wall_s": 0.0}


def _exit_with_parent(parent_pid: int, poll_s: float = 2.0) -> None:
    """Pool initializer: end this worker when the suite process that spawned it is gone.

    A killed suite (``kill``, a CI timeout) otherwise leaves its spawned workers finishing their
    case for minutes, holding the cores that the next run needs.
    """

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="tlsim-parent-watch", daemon=True).start()


def run_inline(
    cases: Sequence[tuple[str, str]],
    out: str,
    on_result: OnResult,
    video_on_failure: bool = True,
    pipeline="auto",
    agent: Optional[str] = None,
) -> None:
    """Run ``cases`` one after another in this process (for debugging and for tests that patch code).

    ``agent``: an agent file in place of each case's (:mod:`tlsim.suite.planner`), on every backend.
    """
    for _name, path in cases:
        on_result(worker.run_case_file(path, out, video_on_failure, pipeline, agent))


def run_local(
    cases: Sequence[tuple[str, str]],
    out: str,
    workers: int,
    on_result: OnResult,
    video_on_failure: bool = True,
    pipeline: str = "auto",
    agent: Optional[str] = None,
) -> None:
    """Run ``cases`` (``(name, case_path)`` pairs) in ``workers`` spawned processes."""
    pending = list(cases)
    while pending:
        # spawn, not fork: a forked child would inherit the parent's libsumo/pybullet state.
        with ProcessPoolExecutor(
            max_workers=max(1, workers),
            mp_context=mp.get_context("spawn"),
            initializer=_exit_with_parent,
            initargs=(os.getpid(),),
        ) as pool:
            futures = {
                pool.submit(worker.run_case_file, path, out, video_on_failure, pipeline, agent): (name, path)
                for name, path in pending
            }
            done: set = set()
            try:
                for fut in as_completed(futures):
                    name, path = futures[fut]
                    try:
                        result = fut.result()
                    except BrokenProcessPool:
                        raise
                    except Exception as err:  # a bug in the runner, not in the case: report, go on
                        result = _crash_result(path, name, f"worker raised {type(err).__name__}: {err}")
                    done.add(name)
                    on_result(result)
            except BrokenProcessPool:
                # A worker died (e.g. a segfault in native code). Which case killed it is unknown:
                # rerun the unfinished ones one at a time, so only the culprit is marked.
                rest = [(n, p) for n, p in pending if n not in done]
                if workers > 1:
                    pending, workers = rest, 1
                    continue
                name, path = rest[0]
                on_result(_crash_result(path, name, "the worker process died (crash in native code)"))
                pending = rest[1:]
                continue
        pending = []


@contextlib.contextmanager
def ray_session(ray, workers: int, address: Optional[str] = None):
    """Ray for the duration of the block: the running one, the cluster at ``address``, or a local
    Ray with ``workers`` CPUs that is shut down afterwards (the suite's and the search's backends)."""
    started = False
    if not ray.is_initialized():
        kwargs = {"address": address} if address else {"num_cpus": max(1, workers), "include_dashboard": False}
        ray.init(log_to_driver=False, configure_logging=False, **kwargs)
        started = True
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def run_ray(
    cases: Sequence[tuple[str, str]],
    out: str,
    workers: int,
    on_result: OnResult,
    address: Optional[str] = None,
    video_on_failure: bool = True,
    pipeline: str = "auto",
    agent: Optional[str] = None,
) -> None:
    """Run ``cases`` as Ray tasks, one CPU each; ``address`` names a cluster, else a local Ray is started.

    The cluster's workers must see the same repository and ``out`` folder (a shared file system),
    because cases are passed by path and artifacts are written by the workers.
    """
    try:
        import ray  # lazy: an optional extra that takes about 1 s to import; only --backend ray uses it
    except ImportError:
        raise TlsimError("--backend ray needs Ray installed", "pip install -e '.[ray]' (or make install)") from None

    with ray_session(ray, workers, address):
        task = ray.remote(num_cpus=1, max_retries=0)(worker.run_case_file)
        refs = {task.remote(path, out, video_on_failure, pipeline, agent): (name, path) for name, path in cases}
        remaining = list(refs)
        while remaining:
            ready, remaining = ray.wait(remaining, num_returns=1)
            for ref in ready:
                name, path = refs[ref]
                try:
                    result = ray.get(ref)
                except Exception as err:  # a worker crash or a runner bug: report, go on
                    result = _crash_result(
                        path, name, f"ray task failed: {type(err).__name__}: {str(err).splitlines()[0]}"
                    )
                on_result(result)
