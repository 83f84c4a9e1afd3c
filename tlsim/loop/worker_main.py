"""``python -m tlsim.loop.worker_main ROLE FD [FD]``: a worker process of the pipelined loop.

Started by :class:`tlsim.loop.workers.WorkerPool` with its end of a socket pair (and, for the
render and recognition workers, the socket between them); not a command for users. The render
worker draws frames into the shared-memory ring; the recognition worker builds the recognizer
from its :class:`~tlsim.loop.workers.RecognizerRecipe` and answers inference requests in order,
each once the render worker has said that its frame is in its slot.
"""

from __future__ import annotations

import collections
import concurrent.futures
import signal
import socket
import sys
import time
from multiprocessing import resource_tracker
from multiprocessing.connection import Connection, wait
from typing import Any, Optional

from tlsim.loop.frames import FrameRing
from tlsim.loop.workers import RecognizerRecipe, describe_error, frame_from
from tlsim.render.backend import PybulletScene
from tlsim.render.camera import Camera
from tlsim.render.renderer import Renderer
from tlsim.render.world import WorldLayout


def _attach(desc: tuple) -> FrameRing:
    ring = FrameRing.attach(*desc)
    # The owner unlinks the block; this process's resource tracker must not do it again on exit.
    resource_tracker.unregister(ring.shm._name, "shared_memory")
    return ring


def render_main(conn: Connection, tell: Optional[Connection]) -> None:
    # One pybullet world serves every episode: a new connection per episode would keep more
    # of each episode's world in the EGL plugin (see PybulletScene.rebuild).
    ring, renderer, world = None, None, None
    try:
        while True:
            msg = conn.recv()
            op = msg[0]
            if op == "stop":
                return
            try:
                if op == "ring":
                    ring = _swap(ring, msg[1])
                    conn.send(("ok",))
                elif op == "open":
                    renderer = _close(renderer)
                    kw = msg[1]
                    want = kw.pop("renderer", "auto")
                    if world is not None and want not in ("auto", world.renderer_name):
                        world = _close(world)
                    if world is None:
                        world = PybulletScene(WorldLayout(), Camera(), want)
                    renderer = Renderer(kw.pop("hdmap"), kw.pop("conditions"), kw.pop("occluders"), world=world, **kw)
                    conn.send(("ok", renderer.renderer_name))
                elif op == "close":
                    renderer = _close(renderer)
                    conn.send(("ok",))
                elif op == "frame":
                    meta = _render_into(renderer, ring, *msg[1:])
                    conn.send(("frame", meta))
                    if tell is not None:
                        tell.send(("frame", meta))
            except Exception as err:
                info = describe_error(err)
                if op == "frame" and tell is not None:
                    tell.send(("failed", msg[1], info))
                conn.send(("error", info))
    except (EOFError, OSError):
        return
    finally:
        _close(renderer)
        _close(world)
        if ring is not None:
            ring.close()


def _render_into(renderer, ring: FrameRing, seq: int, slot: int, args: tuple) -> tuple:
    vehicles, around_xy, pose, t_s, tls, speed, relevant = args
    renderer.sync(vehicles, around_xy=around_xy)
    frame = renderer.capture(pose, t_s, tls, speed, relevant)
    ring.image(slot)[...] = frame.image
    has_mask = frame.lamp_mask is not None
    if has_mask:
        ring.mask(slot)[...] = frame.lamp_mask
    return (seq, slot, frame.t_s, frame.pose, frame.exposure, frame.lights, has_mask)


def _swap(ring: Optional[FrameRing], desc: tuple) -> FrameRing:
    if ring is not None:
        ring.close()
    return _attach(desc)


def _close(renderer):
    if renderer is not None:
        renderer.close()
    return None


class _Recognition:
    """The recognition worker's state: the recognizer, the ring, the render worker's notes.

    A recognizer with ``encode`` / ``finish`` halves (ViTLR: backbone, then head) runs them as a
    two-stage pipeline: frame t+1's backbone in a helper thread while this thread runs frame t's
    head. The backbone reads no history and the heads run in request order, so the detections
    are those of ``infer``; a frame costs the slower half instead of the sum (the rknn
    simulator's backbone and head release the GIL in onnxruntime).
    """

    def __init__(self, conn: Connection) -> None:
        self.conn = conn
        self.recognizer = None
        self.ring: Optional[FrameRing] = None
        self.notes: dict[int, Any] = {}
        self.queue: collections.deque = collections.deque()
        self.started: collections.deque = collections.deque()  # (seq, future or None, error info)
        self.stage: Optional[concurrent.futures.ThreadPoolExecutor] = None
        self.wake_r, self._wake_w = socket.socketpair()  # a finished backbone wakes the event loop

    def start(self, recipe: RecognizerRecipe) -> None:
        self.recognizer = recipe.make(progress=lambda line: self.conn.send(("progress", line)))
        if callable(getattr(self.recognizer, "encode", None)) and callable(getattr(self.recognizer, "finish", None)):
            self.stage = concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="backbone")
        timed = callable(getattr(self.recognizer, "npu_latency_s", None))
        self.conn.send(("ready", getattr(self.recognizer, "name", recipe.perception), timed))

    def close(self) -> None:
        if self.stage is not None:
            self.stage.shutdown(wait=True, cancel_futures=True)
        self.wake_r.close()
        self._wake_w.close()

    def command(self, msg) -> bool:
        """Handle one message from the main process; False to stop."""
        op = msg[0]
        if op == "stop":
            return False
        if op == "ring":
            self.ring = _swap(self.ring, msg[1])
            self.conn.send(("ok",))
        elif op == "reset":
            self.recognizer.reset()
        elif op == "latency":
            self.conn.send(("latency", float(self.recognizer.npu_latency_s(msg[1]))))
        elif op == "infer":
            self.queue.append(msg[1:])
        return True

    def woken(self) -> None:
        self.wake_r.recv(4096)

    def _encode(self, frame) -> tuple:
        t0 = time.perf_counter()
        encoded = self.recognizer.encode(frame)
        return encoded, time.perf_counter() - t0

    def _wake(self, _future) -> None:
        # A done-callback runs once the future reports done(), so the woken loop finds it finished.
        self._wake_w.send(b"x")

    def serve(self) -> None:
        """Start the requests whose frames are ready, in order, and answer the finished ones."""
        while self.queue:
            seq, slot, inline = self.queue[0]
            if inline is None and seq not in self.notes:
                break
            self.queue.popleft()
            note = self.notes.get(seq)
            for old in [k for k in self.notes if k <= seq]:
                del self.notes[old]
            if note is not None and note[0] == "failed":
                self.started.append((seq, None, note[2]))
                continue
            try:
                frame = inline if inline is not None else frame_from(self.ring, note[1], copy=False)
                if self.stage is not None:
                    future = self.stage.submit(self._encode, frame)
                    future.add_done_callback(self._wake)
                    self.started.append((seq, future, None))
                else:
                    t0 = time.perf_counter()
                    dets = self.recognizer.infer(frame)
                    self.started.append((seq, _Done((dets, time.perf_counter() - t0)), None))
            except Exception as err:
                self.started.append((seq, None, describe_error(err)))
        while self.started and (self.started[0][1] is None or self.started[0][1].done()):
            seq, future, error = self.started.popleft()
            if error is not None:
                self.conn.send(("error", seq, error))
                continue
            try:
                if isinstance(future, _Done):
                    dets, seconds = future.result()
                else:
                    encoded, seconds = future.result()
                    t0 = time.perf_counter()
                    dets = self.recognizer.finish(encoded)
                    seconds += time.perf_counter() - t0
                self.conn.send(("dets", seq, dets, seconds))
            except Exception as err:
                self.conn.send(("error", seq, describe_error(err)))


class _Done:
    """A result computed at once, in the queue of started requests beside the backbone futures."""

    def __init__(self, value) -> None:
        self._value = value

    def done(self) -> bool:
        return True

    def result(self):
        return self._value


def recognize_main(conn: Connection, hear: Connection) -> None:
    state = _Recognition(conn)
    try:
        msg = conn.recv()
        try:
            state.start(msg[1])
        except Exception as err:
            conn.send(("error", describe_error(err)))
            return
        sources = [conn, hear, state.wake_r]
        while True:
            for src in wait(sources):
                if src is state.wake_r:
                    state.woken()
                    continue
                try:
                    msg = src.recv()
                except (EOFError, OSError):
                    if src is conn:
                        return
                    sources.remove(src)  # the render worker is gone: inline frames still work
                    continue
                if src is hear:
                    state.notes[msg[1][0] if msg[0] == "frame" else msg[1]] = msg
                elif not state.command(msg):
                    return
            state.serve()
    except (EOFError, OSError):
        return
    finally:
        state.close()
        if state.ring is not None:
            state.ring.close()


def main(argv: list[str]) -> int:
    """Run the worker ``argv[0]`` (``render`` or ``recognize``) on the sockets ``argv[1:]``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the main process's to handle
    role, fds = argv[0], [int(a) for a in argv[1:]]
    conns = [Connection(fd) for fd in fds]
    if role == "render":
        render_main(conns[0], conns[1] if len(conns) > 1 else None)
    elif role == "recognize":
        recognize_main(conns[0], conns[1])
    else:
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
