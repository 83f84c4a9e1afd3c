"""Worker processes of the pipelined loop: one renders the camera, one runs the recognizer.

The main process keeps SUMO, the ego, the selector, the agent and the judge. Each camera step it
asks the **render worker** for frame t (:meth:`WorkerFrames.capture` returns at once); the worker
draws it into a slot of a :class:`~tlsim.loop.frames.FrameRing` in shared memory and tells both
the main process and the **recognition worker** that slot ``seq % slots`` holds frame ``seq``.
When the NPU timing model starts an inference, :meth:`RemoteRecognizer.infer_async` asks the
recognition worker for frame ``seq``'s detections; it reads the pixels from the same slot. Only
small things are pickled (vehicle states, ground truth, detections), never pixels.

The timing model lets this overlap without changing any result: frame t's detections reach
the selector at t + capture delay + NPU latency, one step later at the earliest, so recognising
frame t runs while SUMO steps and the renderer draws frame t + 1. Each worker sees exactly the
calls the sequential loop makes, in the same order, so its output is the same.

Workers are plain ``python -m tlsim.loop.worker_main`` processes over a socket pair, not
``multiprocessing`` children: they never import the user's ``__main__`` (a script without an
``if __name__ == "__main__"`` guard still works) and inherit no libsumo or pybullet state. They
ignore Ctrl-C (the main process shuts them down), and exit on their own when the main process
goes away (their socket closes).
"""

from __future__ import annotations

import collections
import os
import socket
import subprocess
import sys
from dataclasses import dataclass
from multiprocessing import resource_tracker
from multiprocessing.connection import Connection
from multiprocessing.util import Finalize
from pathlib import Path
from typing import Callable, Optional

from tlsim.errors import TlsimError
from tlsim.loop.frames import FrameRing, PendingFrame
from tlsim.loop.names import is_plugin
from tlsim.render.renderer import Frame

#: Frame slots in shared memory: frames in flight plus those a ``queue`` NPU policy keeps waiting.
SLOTS = 12
#: CPU threads of torch / onnxruntime in a recognition worker: the render worker and the main
#: process have the other cores' work, and onnxruntime's spinning thread pool thrashes when its
#: threads outnumber the free cores (the results do not depend on the thread count).
WORKER_THREADS = 1
#: Seconds between checks for an interrupt or a dead worker while waiting for a worker's reply.
RECV_SLICE_S = 0.2
#: Seconds a worker gets to stop cleanly before it is terminated.
STOP_TIMEOUT_S = 5.0
_PACKAGE_ROOT = str(Path(__file__).resolve().parents[2])


class WorkerError(TlsimError):
    """A worker process failed or died."""


@dataclass(frozen=True)
class RecognizerRecipe:
    """What a process needs to build a camera perception's recognizer (picklable).

    Attributes:
        perception: a built-in recognizer name (``gt-boxes``, ``vitlr3``...) or a recognizer ``.py`` path.
        backend: the ViTLR runtime.
        models_dir: the folder holding the ViTLR models (``None``: the repository's ``models/``).
        args: keyword arguments of a recognizer file's ``make_recognizer``, as ``(key, value)`` pairs.
        threads: CPU threads of torch / onnxruntime (``None``: their default).
    """

    perception: str
    backend: str = "rknn"
    models_dir: Optional[str] = None
    args: tuple = ()
    threads: Optional[int] = None

    @classmethod
    def from_spec(cls, spec, threads: Optional[int] = None) -> "RecognizerRecipe":
        """The recipe of an :class:`~tlsim.loop.spec.EpisodeSpec`'s perception."""
        models = str(spec.models_dir) if spec.models_dir else None
        return cls(spec.perception, spec.backend, models, tuple(sorted(spec.perception_args.items())), threads)

    def make(self, progress: Optional[Callable[[str], None]] = None):
        """Build the recognizer (the RKNN build takes about a minute)."""
        if is_plugin(self.perception):
            # lazy: the plugin loader runs user code, only for a recognizer file
            from tlsim.recognition.plugin import load_recognizer

            return load_recognizer(self.perception, **dict(self.args))
        # lazy: the factory pulls in the ViTLR stack on demand
        from tlsim.recognition.factory import MODELS_DIR, make_recognizer

        models = Path(self.models_dir) if self.models_dir else MODELS_DIR
        return make_recognizer(
            self.perception, self.backend, models_dir=models, threads=self.threads, progress=progress
        )


# ---------------------------------------------------------------------------- the main side
class _Proc:
    """One worker process and the main process's end of its socket."""

    def __init__(self, role: str, extra_socks: tuple = ()) -> None:
        self.role = role
        mine, theirs = socket.socketpair()
        fds = [theirs.fileno()] + [s.fileno() for s in extra_socks]
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join(p for p in (_PACKAGE_ROOT, env.get("PYTHONPATH")) if p)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tlsim.loop.worker_main", role, *map(str, fds)],
            pass_fds=fds,
            env=env,
            stdin=subprocess.DEVNULL,
        )
        theirs.close()
        self.conn = Connection(mine.detach())
        self.broken = False

    @property
    def pid(self) -> int:
        return self.proc.pid

    def send(self, msg) -> None:
        try:
            self.conn.send(msg)
        except (OSError, EOFError, ValueError):
            raise self._died() from None

    def recv(self):
        try:
            # Wait in slices: Ctrl-C taken by another thread of this process (a library's) only
            # raises once this thread runs Python again, which a blocking recv would put off
            # until the worker answers; a worker that has exited is noticed too.
            while not self.conn.poll(RECV_SLICE_S):
                if self.proc.poll() is not None:
                    raise EOFError
            msg = self.conn.recv()
        except (OSError, EOFError, ValueError):
            raise self._died() from None
        if msg[0] == "error" and len(msg) == 2:  # ("error", seq, info) answers one request: the caller raises it
            raise _rebuild(self.role, msg[-1])
        return msg

    def _died(self) -> WorkerError:
        self.broken = True
        try:
            code = self.proc.wait(1.0)
        except subprocess.TimeoutExpired:
            code = None
        return WorkerError(
            f"the {self.role} worker died (exit code {code})",
            "rerun; if it happens again run sequentially (--sequential, or pipeline='off') and report it",
        )

    def stop(self) -> None:
        """Ask the worker to exit; terminate it if it does not within :data:`STOP_TIMEOUT_S`."""
        if self.conn is not None:
            try:
                self.conn.send(("stop",))
            except (OSError, EOFError, ValueError):
                pass
            self.conn.close()
            self.conn = None
        try:
            self.proc.wait(STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self.proc.terminate()
            try:
                self.proc.wait(STOP_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def describe_error(err: BaseException) -> tuple:
    if isinstance(err, TlsimError):
        return ("tlsim", type(err).__name__, err.problem, err.fix)
    return ("other", type(err).__name__, str(err).splitlines()[0] if str(err) else "", "")


def _rebuild(role: str, info: tuple) -> TlsimError:
    kind, name, problem, fix = info
    if kind == "tlsim":
        return TlsimError(problem, fix)
    return WorkerError(
        f"the {role} worker raised {name}: {problem}",
        "run sequentially (--sequential, or pipeline='off') to see the traceback",
    )


class RemoteRecognizer:
    """The recognizer that lives in a recognition worker, as the loop's recognizer.

    ``infer_async(frame)`` returns a handle whose ``result()`` waits for the detections; the
    :class:`~tlsim.recognition.pipeline.NpuPipeline` calls it when the NPU would start on the
    frame and collects the result when the timing model delivers it. ``npu_latency_s`` exists
    only when the worker's recognizer has an NPU timing model. ``frames_recognized`` and
    ``recognize_busy_s`` [s] count the worker's inference calls and their wall time since the last
    ``reset``.
    """

    def __init__(self, proc: _Proc, progress: Optional[Callable[[str], None]] = None) -> None:
        self._proc = proc
        while True:
            msg = proc.recv()
            if msg[0] == "progress":
                if progress is not None:
                    progress(msg[1])
                continue
            break
        _, self.name, timed = msg
        self._frames: Optional[WorkerFrames] = None
        self._results: dict = {}
        self._outstanding: collections.OrderedDict = collections.OrderedDict()
        self._latency: dict = {}
        self.frames_recognized, self.recognize_busy_s = 0, 0.0
        if timed:
            self.npu_latency_s = self._npu_latency_s

    def _npu_latency_s(self, chip: str = "rv1126") -> float:
        if chip not in self._latency:
            self._proc.send(("latency", chip))
            self._latency[chip] = float(self._proc.recv()[1])
        return self._latency[chip]

    def attach(self, frames: Optional["WorkerFrames"]) -> None:
        """Read frames from ``frames``' ring (the episode's render worker)."""
        self._frames = frames

    def reset(self) -> None:
        self.drain()
        self._results.clear()
        self.frames_recognized, self.recognize_busy_s = 0, 0.0
        self._proc.send(("reset",))

    def infer_async(self, frame) -> "_Detections":
        frame_seq = getattr(frame, "seq", None)
        seq = self._next_seq(frame_seq)
        if isinstance(frame, PendingFrame) and self._frames is not None and self._frames.holds(frame):
            self._proc.send(("infer", seq, frame.seq % self._frames.ring.slots, None))
        else:
            # A frame already out of its slot (or rendered here): its pixels go along.
            self._proc.send(("infer", seq, None, frame.result() if isinstance(frame, PendingFrame) else frame))
        self._outstanding[seq] = True
        return _Detections(self, seq)

    def _next_seq(self, frame_seq: Optional[int]) -> int:
        # Requests carry the frame's number, so the worker can pair them with the render worker's notes.
        if frame_seq is not None:
            return frame_seq
        self._inline = getattr(self, "_inline", 0) - 1
        return self._inline

    def infer(self, frame) -> list:
        return self.infer_async(frame).result()

    def wait_for(self, seq: int) -> None:
        """Block until request ``seq`` (if any) has been answered; its result is kept."""
        while seq in self._outstanding:
            msg = self._proc.recv()
            self._outstanding.pop(msg[1], None)
            if msg[0] == "error":
                raise _rebuild(self._proc.role, msg[2])
            self._results[msg[1]] = msg[2]
            self.frames_recognized += 1
            self.recognize_busy_s += msg[3]

    def take(self, seq: int) -> list:
        self.wait_for(seq)
        return self._results.pop(seq)

    def drain(self) -> None:
        """Wait for every outstanding request (their results are dropped)."""
        for seq in list(self._outstanding):
            self.wait_for(seq)
        self._results.clear()


class _Detections:
    def __init__(self, client: RemoteRecognizer, seq: int) -> None:
        self._client, self._seq, self._value = client, seq, None

    def result(self) -> list:
        if self._value is None:
            self._value = self._client.take(self._seq)
        return self._value


class WorkerFrames:
    """The episode's frames from the render worker (see :class:`~tlsim.loop.frames.LocalFrames`).

    ``capture`` returns a :class:`PendingFrame` at once. Slot ``seq % slots`` is reused only
    after the main process has its copy of the frame that was there and no recognition request
    still reads it.
    """

    def __init__(self, pool: "WorkerPool", renderer_name: str) -> None:
        self.pool, self.ring, self.renderer_name = pool, pool.ring, renderer_name
        self._owner: dict[int, PendingFrame] = {}
        self._done: dict[int, Frame] = {}
        self._requested: collections.deque = collections.deque()

    def capture(self, vehicles, around_xy, pose, t_s, tls_states, ego_speed_mps, relevant_heads) -> PendingFrame:
        seq = self.pool.next_seq()
        slot = seq % self.ring.slots
        self._free(slot)
        args = (list(vehicles), around_xy, pose, t_s, tls_states, ego_speed_mps, list(relevant_heads))
        self.pool.render.send(("frame", seq, slot, args))
        self._requested.append(seq)
        pending = PendingFrame(seq, t_s, self._fetch)
        self._owner[slot] = pending
        return pending

    def holds(self, frame: PendingFrame) -> bool:
        """``frame``'s pixels are still in its slot."""
        return self._owner.get(frame.seq % self.ring.slots) is frame

    def _free(self, slot: int) -> None:
        prev = self._owner.pop(slot, None)
        if prev is None:
            return
        prev.result()
        if self.pool.recognizer is not None:
            self.pool.recognizer.wait_for(prev.seq)

    def _fetch(self, seq: int) -> Frame:
        while seq not in self._done:
            if not self._requested:
                raise WorkerError(f"frame {seq} was never requested from the render worker", "report this as a bug")
            try:
                _, meta = self.pool.render.recv()
            finally:
                self._requested.popleft()
            self._done[meta[0]] = frame_from(self.ring, meta, copy=True)
        return self._done.pop(seq)

    def close(self) -> None:
        """Collect the frames still being drawn and close the episode's renderer."""
        if self.pool.broken:
            self._owner.clear()
            self._done.clear()
            return
        try:
            while self._requested:
                self._fetch(self._requested[0])
            if self.pool.recognizer is not None:
                self.pool.recognizer.drain()
            self.pool.render.send(("close",))
            self.pool.render.recv()
        finally:
            self._owner.clear()
            self._done.clear()


def frame_from(ring: FrameRing, meta: tuple, copy: bool) -> Frame:
    seq, slot, t_s, pose, exposure, lights, has_mask = meta
    image = ring.image(slot)
    mask = ring.mask(slot) if has_mask else None
    if copy:
        image = image.copy()
        mask = None if mask is None else mask.copy()
    return Frame(image, t_s, pose, exposure, lights, mask)


class WorkerPool:
    """A render worker and, for a recognizer ``recipe``, a recognition worker, reused across episodes.

    Args:
        recipe: the recognizer to run in its own process, or ``None`` (render worker only).
        progress: callable(str) for the recognizer's start-up lines (the RKNN build).
    """

    def __init__(self, recipe: Optional[RecognizerRecipe] = None, progress=None) -> None:
        self.recipe = recipe
        #: Episodes this pool was handed out for (:class:`~tlsim.loop.build.Resources` replaces it after ``POOL_EPISODES``).
        self.episodes = 0
        self.ring: Optional[FrameRing] = None
        self.recognizer: Optional[RemoteRecognizer] = None
        self._seq = 0
        self.render: Optional[_Proc] = None
        self._recog: Optional[_Proc] = None
        # What exists now, for close() and for the exit of this process if nobody closes the pool
        # (multiprocessing's finalizers run in its child processes too, where atexit does not).
        self._live: dict = {"procs": [], "ring": None}
        Finalize(self, _shutdown, args=(self._live,), exitpriority=10)
        # The shared-memory ring registers with multiprocessing's resource tracker, a process
        # started on first use: start it now, so that a Ctrl-C early in the episode cannot catch
        # it half-started (it ignores SIGINT only once running).
        resource_tracker.ensure_running()
        try:
            if recipe is None:
                self.render = _Proc("render")
                self._live["procs"].append(self.render)
            else:
                # The render worker tells the recognition worker directly when a slot is ready.
                tell, hear = socket.socketpair()
                self.render = _Proc("render", (tell,))
                self._live["procs"].append(self.render)
                self._recog = _Proc("recognize", (hear,))
                self._live["procs"].insert(0, self._recog)
                tell.close()
                hear.close()
                self._recog.send(("recipe", recipe))
                self.recognizer = RemoteRecognizer(self._recog, progress)
        except BaseException:
            self.close()
            raise

    def abandon(self) -> None:
        """Give the pool up without another word to its workers: Ctrl-C may have cut a message in half.

        The episode's close then skips collecting what is in flight, :meth:`close` stops the
        workers (terminating those that do not stop) and :class:`~tlsim.loop.build.Resources`
        starts a new pool for the next episode.
        """
        for proc in (self.render, self._recog):
            if proc is not None:
                proc.broken = True

    @property
    def broken(self) -> bool:
        """A worker died or the pool was closed: it cannot run another episode."""
        procs = (self.render, self._recog)
        return self.render is None or any(p is not None and (p.broken or p.proc.poll() is not None) for p in procs)

    @property
    def pids(self) -> list[int]:
        return [p.pid for p in (self.render, self._recog) if p is not None]

    def next_seq(self) -> int:
        self._seq += 1
        return self._seq

    def frames(self, world) -> WorkerFrames:
        """Open the episode's renderer in the render worker (``world``: an :class:`~tlsim.loop.closed_loop.EpisodeWorld`)."""
        k = world.camera.intrinsics
        w, h = int(k.width_px), int(k.height_px)
        if self.ring is None or (self.ring.width, self.ring.height) != (w, h):
            if self.ring is not None:
                self.ring.close()
            self.ring = self._live["ring"] = FrameRing(w, h, SLOTS)
            for proc in (self.render, self._recog):
                if proc is not None:
                    proc.send(("ring", self.ring.describe()))
                    proc.recv()
        renderer = {
            "hdmap": world.hdmap,
            "conditions": world.conditions,
            "occluders": world.scene.spec.occluders,
            "seed": world.seed,
            "renderer": world.renderer,
            "camera": world.camera,
        }
        self.render.send(("open", renderer))
        frames = WorkerFrames(self, self.render.recv()[1])
        if self.recognizer is not None:
            self.recognizer.attach(frames)
        return frames

    def close(self) -> None:
        """Stop the workers and free the shared memory (safe to call twice)."""
        _shutdown(self._live)
        self._recog = self.render = None
        self.recognizer = None
        self.ring = None

    def __enter__(self) -> "WorkerPool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _shutdown(live: dict) -> None:
    procs, live["procs"] = live["procs"], []
    for proc in procs:
        proc.stop()
    ring, live["ring"] = live["ring"], None
    if ring is not None:
        ring.close()
