"""One case as a unit of work for a backend, its wall-clock limit, its log, and the ``error`` result
written when the process running it hangs or dies.

A case that the suite cannot finish is never a ``pass`` and never a ``fail`` (the judge did not
score it): it is an ``error`` whose ``cause`` says why, e.g. ``{"kind": "timeout", "timeout_s":
600}``, ``{"kind": "signal", "signal": "SIGKILL"}`` or ``{"kind": "exit", "exit_code": 3}``, with
the last lines the case printed (its log is ``OUT/logs/NAME.log``).
"""

from __future__ import annotations

import os
import signal
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

#: Wall seconds a case may take before it is stopped: a floor, plus a multiple of its estimated
#: cost (:func:`tlsim.suite.runner.estimated_cost`), generous enough for a loaded 2-core machine
#: and a video rerun of a failing case: the limit catches hangs, not slow cases.
TIMEOUT_FLOOR_S = 300.0
TIMEOUT_PER_COST = 6.0
LOG_TAIL_LINES = 8


@dataclass(frozen=True)
class Job:
    """A case to run: its name, its YAML file and its wall-clock limit [s]."""

    name: str
    path: str
    timeout_s: float


def default_timeout_s(estimated_cost_s: float) -> float:
    """The wall-clock limit [s] of a case whose estimated cost is ``estimated_cost_s`` [s]."""
    return TIMEOUT_FLOOR_S + TIMEOUT_PER_COST * estimated_cost_s


def log_path(out: str | os.PathLike, name: str) -> Path:
    """Where the output of case ``name`` goes while it runs (stdout and stderr, native code included)."""
    return Path(out) / "logs" / f"{name}.log"


def redirect_output(path: Path) -> None:
    """Send this process's stdout and stderr (file descriptors 1 and 2) to ``path``, truncated.

    At the descriptor level, so what native libraries print (SUMO, EGL, RKNN) lands there too.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    sys.stdout.flush()
    sys.stderr.flush()
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    try:
        os.dup2(fd, 1)
        os.dup2(fd, 2)
    finally:
        os.close(fd)


def log_tail(path: Path, lines: int = LOG_TAIL_LINES) -> list[str]:
    """The last ``lines`` non-empty lines of ``path`` (``[]`` if it does not exist)."""
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            fh.seek(max(0, fh.tell() - 16384))
            text = fh.read().decode("utf-8", "replace")
    except OSError:
        return []
    return [ln.rstrip() for ln in text.splitlines() if ln.strip()][-lines:]


def describe_exit(exit_code: Optional[int]) -> dict:
    """A ``cause`` for a process that ended with ``exit_code`` (negative: killed by that signal)."""
    if exit_code is not None and exit_code < 0:
        try:
            name = signal.Signals(-exit_code).name
        except ValueError:
            name = f"signal {-exit_code}"
        return {"kind": "signal", "signal": name}
    return {"kind": "exit", "exit_code": exit_code}


def cause_text(cause: dict) -> str:
    """``cause`` as a phrase: ``timed out after 300 s``, ``killed by SIGKILL``, ``exited with code 3``."""
    kind = cause.get("kind")
    if kind == "timeout":
        return f"timed out after {cause['timeout_s']:.0f} s (the case's wall-clock limit; --case-timeout S sets it)"
    if kind == "signal":
        return f"the worker process was killed by {cause['signal']}"
    if kind == "exit":
        return f"the worker process exited with code {cause['exit_code']}"
    if kind == "lost":
        return f"the worker was lost: {cause.get('detail', '')}".rstrip(": ")
    return str(cause.get("detail", kind))


def error_result(job, cause: dict, out: str | os.PathLike, wall_s: float) -> dict:
    """The ``error`` result of ``job`` (a :class:`Job`, or any object with ``name``), whose process
    hung or died, with the last lines it printed."""
    tail = log_tail(log_path(out, job.name))
    reasons = [cause_text(cause)]
    if tail:
        reasons.append("last output: " + " | ".join(tail[-3:])[:400])
    return {
        "name": job.name,
        "file": Path(getattr(job, "path", "")).name,
        "status": "error",
        "reasons": reasons,
        "cause": {**cause, "log": str(log_path(out, job.name)), "log_tail": tail},
        "wall_s": round(wall_s, 3),
    }
