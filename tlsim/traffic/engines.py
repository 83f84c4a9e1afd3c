"""Starting SUMO's two engines, libsumo (in this process) and TraCI (a ``sumo`` child process).

With :mod:`tlsim.traffic.session`, the only importers of libsumo and traci in tlsim.
"""

from __future__ import annotations

import contextlib
import io
import os
import socket
import subprocess
import tempfile

from tlsim import sumo_home
from tlsim.errors import NetworkError


def libsumo():
    import libsumo  # lazy: loading SUMO takes 0.45 s; tools that never simulate (maps, scene builds) skip it

    return libsumo


def traci_module():
    import traci  # lazy: only sessions beyond the first in a process use TraCI

    return traci


def sumo_complaint(cmd: list[str], timeout_s: float = 60.0) -> str:
    """SUMO's first ``Error:`` line for ``cmd``, run in the binary, or ``""``.

    Only called after a start failed, so the run stops at the failing option or file; ``--end 0``
    bounds it if the binary starts where libsumo did not.
    """
    try:
        proc = subprocess.run(
            [str(sumo_home.binary("sumo")), *cmd[1:], "--end", "0"],
            capture_output=True,
            text=True,
            timeout=timeout_s,
            env=sumo_home.environment(),
        )
    except Exception:  # a diagnosis only: it must never hide the failure it explains
        return ""
    return first_error(proc.stderr + proc.stdout)


def first_error(text: str) -> str:
    """The first ``Error:`` message in SUMO's output (with its continuation line), or ``""``."""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    for i, line in enumerate(lines):
        if line.startswith("Error:"):
            msg = line[len("Error:") :].strip()
            # "While processing option 'seed':" continues with the value on the next line.
            if msg.endswith(":") and i + 1 < len(lines):
                msg = f"{msg} {lines[i + 1]}"
            return msg
    return ""


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


class StartFailed(Exception):
    """SUMO did not start; ``detail`` is its first complaint (from its stderr)."""

    def __init__(self, detail: str) -> None:
        super().__init__(detail)
        self.detail = detail


def start_traci(cmd: list[str], connect_timeout_s: float = 60.0):
    """Start the ``sumo`` binary on ``cmd`` with a TraCI port; returns ``(connection, constants)``.

    The connection is not put in traci's global pool (no label), so sessions never switch each
    other's connection. Polling every 20 ms instead of traci.start's 1 s saves a second per reset.
    Raises :class:`StartFailed` with SUMO's complaint when the process does not come up.
    """
    traci = traci_module()
    wait_s = 0.02
    fd, err_path = tempfile.mkstemp(prefix="tlsim-sumo-", suffix=".err")
    try:
        with os.fdopen(fd, "wb") as err:
            proc = subprocess.Popen(
                [str(sumo_home.binary("sumo")), *cmd[1:], "--remote-port", str(_free_port())],
                stdout=subprocess.DEVNULL,
                stderr=err,
                env=sumo_home.environment(),
            )
        port = int(proc.args[-1])
        try:
            # traci prints each retry to stdout; a user's script should not see them.
            with contextlib.redirect_stdout(io.StringIO()):
                conn = traci.connect(port, int(connect_timeout_s / wait_s), "localhost", proc, wait_s)
        except BaseException as failure:
            if proc.poll() is None:
                proc.kill()
            proc.wait()
            if not isinstance(failure, Exception):
                raise
            with open(err_path, encoding="utf-8", errors="replace") as f:
                raise StartFailed(first_error(f.read()) or first_line(failure)) from None
    finally:
        with contextlib.suppress(OSError):
            os.unlink(err_path)
    return conn, traci.constants


def start_error(scene_name: str, cmd: list[str], err: BaseException) -> NetworkError:
    """The error for a failed start of scene ``scene_name``, with SUMO's own first complaint.

    libsumo's exception says only "Could not parse commandline options" while SUMO printed the
    option and value to stderr, so for libsumo the command line is rerun once in the ``sumo``
    binary (it stops at the same point) to read that line; a TraCI process's stderr was kept.
    """
    detail = err.detail if isinstance(err, StartFailed) else (sumo_complaint(cmd) or first_line(err))
    if "option" in detail.lower():
        return NetworkError(
            f"SUMO rejected its command line for scene {scene_name}: {detail}",
            "check the value tlsim passed for that option (SessionConfig / the scene's sumo settings)",
        )
    return NetworkError(
        f"SUMO could not load scene {scene_name}: {detail}", "check the network and route files named in the message"
    )


def first_line(err: BaseException) -> str:
    """The first line of an exception's message (its type name when empty)."""
    text = str(err).strip() or type(err).__name__
    return text.splitlines()[0]
