"""The local backend's worker processes: each case with a wall-clock limit, and isolated.

Each worker is a spawned process, in a process group of its own, that runs cases one after
another (keeping its recognizer and loop workers from case to case, see
:func:`tlsim.suite.worker.resources`). The parent hands a worker one case at a time and waits for
its result, for the worker's death, or for the case's deadline, whichever comes first:

- a result is passed on;
- a worker that dies (a segfault in native code, the OOM killer, SIGKILL) gives its case an
  ``error`` result naming the signal or exit code, and a fresh worker takes the next case;
- a case past its deadline has its worker's whole process group killed (the loop's render and
  ViTLR workers with it) and gets an ``error`` result naming the timeout.

Either way the other cases go on, and the error carries the last lines the case printed.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import threading
import time
import traceback
from multiprocessing.connection import wait
from typing import Callable, Optional, Sequence

from tlsim.suite.jobs import Job, describe_exit, error_result, log_path, redirect_output

OnResult = Callable[[dict], None]
_KILL_WAIT_S = 10.0


def _exit_with_parent(parent_pid: int, poll_s: float = 2.0) -> None:
    """End this worker when the suite process that spawned it is gone.

    A killed suite (``kill``, a CI timeout) otherwise leaves its workers finishing their case for
    minutes, holding the cores that the next run needs.
    """

    def watch() -> None:
        while True:
            time.sleep(poll_s)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="tlsim-parent-watch", daemon=True).start()


def run_suite_job(job: Job, out: str, *options) -> dict:
    """The suite's target: run the case file of ``job`` (:func:`tlsim.suite.worker.run_case_file`)."""
    # lazy: the worker module pulls in the loop (torch, pybullet); the parent never needs it
    from tlsim.suite import worker

    return worker.run_case_file(job.path, out, *options)


def _serve(conn, parent_pid: int, out: str, target: Callable, options: tuple) -> None:
    """A worker's main: run each job the parent sends until it sends ``None``."""
    os.setpgrp()  # a timeout kills this group: the worker and the loop workers it starts
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops the workers
    _exit_with_parent(parent_pid)
    while True:
        job = conn.recv()
        if job is None:
            return
        redirect_output(log_path(out, job.name))
        try:
            result = target(job, out, *options)
        except Exception as err:  # a bug in the runner, not in the case: report it, go on
            last = traceback.format_exc().strip().splitlines()[-1]
            result = {"name": job.name, "status": "error", "reasons": [f"worker raised {last}"], "wall_s": 0.0}
            result["cause"] = {"kind": "exception", "detail": f"{type(err).__name__}: {err}"}
        conn.send(result)


class _Slot:
    """One worker process and the job it is running, if any."""

    def __init__(self, ctx, out: str, target: Callable, options: tuple) -> None:
        self.conn, child = ctx.Pipe()
        args = (child, os.getpid(), out, target, options)
        self.proc = ctx.Process(target=_serve, args=args, name="tlsim-worker")
        self.proc.start()
        child.close()
        self.job = None
        self.started = 0.0

    def give(self, job) -> bool:
        """Hand ``job`` to this worker; False (and no job taken) if the worker is gone."""
        if not self.proc.is_alive():
            return False
        try:
            self.conn.send(job)
        except (OSError, ValueError):  # the pipe broke: it died just now
            return False
        self.job, self.started = job, time.monotonic()
        return True

    @property
    def deadline(self) -> float:
        return self.started + self.job.timeout_s if self.job else float("inf")

    def kill(self) -> None:
        """Kill the worker's process group (the worker and its loop workers) and reap it."""
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):  # its group is not made yet, or is gone
            if self.proc.exitcode is None:
                self.proc.kill()
        self.proc.join(_KILL_WAIT_S)
        self.conn.close()

    def stop(self) -> None:
        """Ask an idle worker to exit; kill it if it does not."""
        try:
            self.conn.send(None)
        except (OSError, ValueError):
            pass
        self.proc.join(_KILL_WAIT_S)
        self.kill()


class IsolatedPool:
    """``workers`` isolated worker processes, kept across :meth:`run` calls until :meth:`close`.

    Args:
        out: the output folder (logs go to ``out/logs/NAME.log``).
        workers: at most this many processes at once.
        target: a module-level function ``target(job, out, *options) -> dict`` run in the
            workers (spawned, so it is passed by reference); ``job`` has ``name`` and
            ``timeout_s`` [s].
        options: the trailing arguments of ``target``.
    """

    def __init__(self, out: str, workers: int, target: Callable = run_suite_job, options: tuple = ()) -> None:
        # spawn, not fork: a forked child would inherit the parent's libsumo/pybullet state.
        self.ctx = mp.get_context("spawn")
        self.out, self.workers, self.target, self.options = out, max(1, workers), target, options
        self.slots: list[_Slot] = []

    def __enter__(self) -> "IsolatedPool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def run(self, jobs: Sequence, on_result: OnResult) -> None:
        """Run ``jobs``; ``on_result`` gets each result in the parent as it arrives (an ``error``
        result, :func:`tlsim.suite.jobs.error_result`, for a job that timed out or whose worker died)."""
        pending = list(jobs)
        try:
            while pending or any(s.job for s in self.slots):
                for slot in [s for s in self.slots if s.job is None]:
                    if not pending:
                        break
                    if not slot.give(pending[0]):  # it exited after its last result: replace it
                        slot.kill()
                        self.slots.remove(slot)
                        continue
                    pending.pop(0)
                while pending and len(self.slots) < self.workers:
                    slot = _Slot(self.ctx, self.out, self.target, self.options)
                    job = pending.pop(0)
                    if slot.give(job):
                        self.slots.append(slot)
                    else:  # a worker that dies at its start: the job's error, not a retry loop
                        slot.proc.join(_KILL_WAIT_S)
                        on_result(error_result(job, describe_exit(slot.proc.exitcode), self.out, 0.0))
                        slot.kill()
                busy = [s for s in self.slots if s.job]
                if not busy:
                    continue
                nearest = min(s.deadline for s in busy)
                timeout = None if nearest == float("inf") else max(0.0, nearest - time.monotonic())
                ready = wait([s.conn for s in busy] + [s.proc.sentinel for s in busy], timeout=timeout)
                for slot in busy:
                    if _collect(slot, ready, self.out, on_result) is False:
                        self.slots.remove(slot)
        except BaseException:
            self.close()  # an interrupted run leaves no job running
            raise

    def close(self) -> None:
        for slot in self.slots:
            if slot.job:
                slot.kill()
            else:
                slot.stop()
        self.slots = []


def run_jobs(jobs: Sequence[Job], out: str, workers: int, on_result: OnResult, options: tuple = ()) -> None:
    """Run the suite's ``jobs`` on ``workers`` isolated processes (see :class:`IsolatedPool`).

    ``options``: the trailing arguments of :func:`tlsim.suite.worker.run_case_file`.
    """
    with IsolatedPool(out, workers, run_suite_job, options) as pool:
        pool.run(jobs, on_result)


def _collect(slot: _Slot, ready: list, out: str, on_result: OnResult) -> Optional[bool]:
    """Pass on what ``slot`` has to report: True (a result; the worker is free), False (the worker
    died or was killed at its job's deadline; it is gone), None (still running)."""
    job = slot.job
    wall = time.monotonic() - slot.started
    if slot.conn in ready:
        try:
            result = slot.conn.recv()
        except (EOFError, OSError):
            result = None
        if result is not None:
            slot.job = None
            on_result(result)
            return True
    if slot.conn in ready or slot.proc.sentinel in ready:
        slot.proc.join(_KILL_WAIT_S)
        code = slot.proc.exitcode
        slot.kill()  # the loop workers it left behind
        on_result(error_result(job, describe_exit(code), out, wall))
        return False
    if time.monotonic() >= slot.deadline:
        slot.kill()
        on_result(error_result(job, {"kind": "timeout", "timeout_s": job.timeout_s}, out, wall))
        return False
    return None
