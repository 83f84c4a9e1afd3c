"""The suite's Ray backend: one task per case, with the local backend's limits and a retry on a lost worker.

- **A wall-clock limit per case.** A task writes ``OUT/logs/NAME.start`` when a worker begins it;
  the driver counts the case's limit from when it sees that file (a queued task is not timed), and
  cancels the task past it (``ray.cancel(force=True)`` kills its worker): an ``error`` result,
  cause ``timeout``.
- **A lost worker is retried once.** A task whose worker died (SIGKILL, the OOM killer, a segfault,
  a node that left) is submitted once more, on another node where the cluster has one; the first
  attempt is kept in the result's ``attempts``. A second loss is an ``error`` (cause ``lost``).
  What a retried pass counts as is the runner's rule (:func:`tlsim.suite.runner.finalize`).
- **A lost cluster ends the run** with one :class:`~tlsim.errors.TlsimError` line; every result
  that arrived is already on disk, so the same command resumes.

The cluster's workers must see the same repository and ``out`` folder (a shared file system),
because cases are passed by path and artifacts and logs are written by the workers.
"""

from __future__ import annotations

import contextlib
import json
import os
import socket
import time
from pathlib import Path
from typing import Callable, Optional, Sequence

from tlsim.errors import TlsimError
from tlsim.suite import worker
from tlsim.suite.jobs import Job, error_result, log_path, redirect_output

OnResult = Callable[[dict], None]
POLL_S = 1.0
#: Consecutive failed probes of the cluster's GCS before the run gives up (about 3 probes a 2 s).
LOST_AFTER_PROBES = 3
_PROBE_EVERY_S = 2.0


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


def start_marker(out: str, name: str) -> Path:
    return log_path(out, name).with_suffix(".start")


def run_case_task(job: Job, out: str, options: tuple) -> dict:
    """The Ray task: note where and when it started, then run the case like a local worker does."""
    # lazy: only inside a Ray worker
    import ray

    marker = start_marker(out, job.name)
    marker.parent.mkdir(parents=True, exist_ok=True)
    info = {"pid": os.getpid(), "node_id": ray.get_runtime_context().get_node_id(), "t": time.time()}
    marker.write_text(json.dumps(info))
    redirect_output(log_path(out, job.name))
    return worker.run_case_file(job.path, out, *options)


class _Cluster:
    """Liveness of the cluster the driver is attached to, from TCP probes of its GCS."""

    def __init__(self, ray) -> None:
        host, _, port = ray.get_runtime_context().gcs_address.rpartition(":")
        self.addr = (host, int(port))
        self.failures = 0
        self.next_probe = 0.0

    def check(self) -> None:
        now = time.monotonic()
        if now < self.next_probe:
            return
        self.next_probe = now + _PROBE_EVERY_S
        try:
            socket.create_connection(self.addr, timeout=2.0).close()
            self.failures = 0
        except OSError:
            self.failures += 1
            if self.failures >= LOST_AFTER_PROBES:
                raise lost_cluster(f"its GCS at {self.addr[0]}:{self.addr[1]} stopped answering") from None


def lost_cluster(detail: str) -> TlsimError:
    return TlsimError(
        f"lost the Ray cluster ({detail})",
        "finished cases are kept: start the cluster again (or drop --ray-address) and rerun the same command to resume",
    )


class _Running:
    """One submitted attempt of a job."""

    def __init__(self, job: Job, attempts: list, avoid_node: Optional[str] = None) -> None:
        self.job, self.attempts, self.avoid_node = job, attempts, avoid_node
        self.seen_start: Optional[float] = None
        self.cancelled = False
        self.submitted = time.monotonic()


def _retry_options(ray, avoid_node: Optional[str]) -> dict:
    """Scheduling for a retry: softly on a live node other than ``avoid_node``, if there is one."""
    # lazy: a Ray submodule, loaded only for a retry
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    others = [n["NodeID"] for n in ray.nodes() if n.get("Alive") and n["NodeID"] != avoid_node]
    if not avoid_node or not others:
        return {}
    return {"scheduling_strategy": NodeAffinitySchedulingStrategy(others[0], soft=True)}


def _node_of(out: str, name: str) -> Optional[str]:
    try:
        return json.loads(start_marker(out, name).read_text()).get("node_id")
    except (OSError, ValueError):
        return None


def run_ray(
    jobs: Sequence[Job], out: str, workers: int, on_result: OnResult, address: Optional[str], options: tuple
) -> None:
    """Run ``jobs`` as Ray tasks, one CPU each; ``address`` names a cluster, else a local Ray is started."""
    try:
        import ray  # lazy: an optional extra that takes about 1 s to import; only --backend ray uses it
    except ImportError:
        raise TlsimError("--backend ray needs Ray installed", "pip install -e '.[ray]' (or make install)") from None
    with ray_session(ray, workers, address):
        task = ray.remote(num_cpus=1, max_retries=0)(run_case_task)
        cluster = _Cluster(ray)
        running: dict = {}

        def submit(job: Job, attempts: list, avoid: Optional[str] = None) -> None:
            start_marker(out, job.name).unlink(missing_ok=True)
            ref = task.options(**_retry_options(ray, avoid)).remote(job, out, options)
            running[ref] = _Running(job, attempts, avoid)

        for job in jobs:
            submit(job, [])
        while running:
            try:
                ready, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
            except (ray.exceptions.RaySystemError, ConnectionError) as err:
                raise lost_cluster(f"{type(err).__name__}: {str(err).splitlines()[0]}") from None
            for ref in ready:
                _finish(ray, running.pop(ref), ref, out, on_result, submit)
            _enforce_limits(ray, running, out)
            cluster.check()


def _finish(ray, run: _Running, ref, out: str, on_result: OnResult, submit) -> None:
    job, wall = run.job, time.monotonic() - (run.seen_start or run.submitted)
    try:
        result = ray.get(ref)
    except ray.exceptions.RayTaskError as err:  # the runner raised: a bug, not a lost worker
        first = str(err).strip().splitlines()[-1][:300]
        result = error_result(job, {"kind": "exception", "detail": first}, out, wall)
    except ray.exceptions.RayError as err:
        if run.cancelled:
            result = error_result(job, {"kind": "timeout", "timeout_s": job.timeout_s}, out, wall)
        else:
            kind = "node_lost" if isinstance(err, (ray.exceptions.NodeDiedError,)) else "lost"
            detail = f"{type(err).__name__}: {str(err).strip().splitlines()[0][:200]}"
            result = error_result(job, {"kind": kind, "detail": detail}, out, wall)
            if not run.attempts:  # the first loss: once more, elsewhere if possible
                submit(job, [result], _node_of(out, job.name))
                return
    if run.attempts:
        result = {**result, "attempts": run.attempts + list(result.get("attempts", []))}
    on_result(result)


def _enforce_limits(ray, running: dict, out: str) -> None:
    """Start each task's clock when its start marker appears; cancel a task past its limit."""
    now = time.monotonic()
    for ref, run in running.items():
        if run.cancelled:
            continue
        if run.seen_start is None:
            if start_marker(out, run.job.name).exists():
                run.seen_start = now
            continue
        if now - run.seen_start > run.job.timeout_s:
            ray.cancel(ref, force=True)
            run.cancelled = True
