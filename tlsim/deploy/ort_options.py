"""onnxruntime session options shared by every ViTLR session on the CPU.

onnxruntime's intra-op thread pool spins between operators by default. On this project's
machines (2 cores) the closed loop's main process renders and steps SUMO beside inference, and
tests and suites run several processes at once: a spinning pool then competes with the work it
waits for. Measured on this machine with another busy process beside it, 40 backbone runs of
ViTLR-3 took 3.6 s of CPU with two spinning threads and 2.0 s without spinning, and ran faster
too (docs/experiments.md, section 10). The outputs do not depend on either setting.
"""

from __future__ import annotations

import os
from typing import Mapping, Optional

import onnxruntime as ort

#: Session configuration entries every session gets: no busy-waiting in the thread pools.
NO_SPIN = {"session.intra_op.allow_spinning": "0", "session.inter_op.allow_spinning": "0"}


def session_options(threads: Optional[int] = None, config: Optional[Mapping[str, str]] = None) -> ort.SessionOptions:
    """Options for a CPU session: ``threads`` intra-op threads, one inter-op thread, errors-only
    logging, no spinning, plus ``config`` entries.

    ``threads=None`` follows ``OMP_NUM_THREADS`` when it is set, as torch does (``make test``
    sets it to 1: its processes share the cores), else onnxruntime's default of one per core.
    """
    opts = ort.SessionOptions()
    if threads is None and os.environ.get("OMP_NUM_THREADS", "").isdigit():
        threads = int(os.environ["OMP_NUM_THREADS"])
    if threads:
        opts.intra_op_num_threads = int(threads)
        opts.inter_op_num_threads = 1
    opts.log_severity_level = 3
    for key, value in {**NO_SPIN, **(config or {})}.items():
        opts.add_session_config_entry(key, value)
    return opts
