"""Where the loop's camera frames come from: the renderer in this process, or a render worker.

The loop asks a frame source for the frame of each camera step with :meth:`capture`:

* :class:`LocalFrames` renders it at once with a :class:`~tlsim.render.renderer.Renderer`
  in this process and returns the :class:`~tlsim.render.renderer.Frame`;
* the worker source of :mod:`tlsim.loop.workers` sends the request to a render process and
  returns a :class:`PendingFrame` at once; the pixels land in a :class:`FrameRing` slot of
  shared memory, and :meth:`PendingFrame.result` waits for them.

:func:`materialize` turns either into a plain ``Frame``; code that reads pixels or ground truth
calls it, so the rest of the loop does not care where a frame was made.
"""

from __future__ import annotations

import os
import uuid
from multiprocessing import shared_memory
from typing import Callable, Iterable, Optional, Union

import numpy as np

from tlsim.render.camera import Pose
from tlsim.render.renderer import Frame, Renderer

#: Shared-memory blocks of the loop are named ``tlsim-<pid>-<hex>`` (``/dev/shm`` on Linux), so a
#: leak is easy to find and the tests can check that none is left.
SHM_PREFIX = "tlsim-"


class FrameRing:
    """``slots`` frames of ``height`` x ``width`` RGB uint8 plus a bool lamp mask, in one shared-memory block.

    The process that creates the ring owns (and unlinks) it; the others :meth:`attach` by name.
    """

    def __init__(self, width: int, height: int, slots: int, name: Optional[str] = None) -> None:
        self.width, self.height, self.slots = int(width), int(height), int(slots)
        self._rgb = self.height * self.width * 3
        self._stride = self._rgb + self.height * self.width
        self.owner = name is None
        if self.owner:
            name = f"{SHM_PREFIX}{os.getpid()}-{uuid.uuid4().hex[:10]}"
            self.shm = shared_memory.SharedMemory(name=name, create=True, size=self._stride * self.slots)
        else:
            self.shm = shared_memory.SharedMemory(name=name)
        self.name = self.shm.name

    @classmethod
    def attach(cls, name: str, width: int, height: int, slots: int) -> "FrameRing":
        return cls(width, height, slots, name=name)

    def describe(self) -> tuple:
        """``(name, width, height, slots)``: what another process needs to :meth:`attach`."""
        return self.name, self.width, self.height, self.slots

    def image(self, slot: int) -> np.ndarray:
        """The ``(H, W, 3)`` uint8 view of ``slot``."""
        off = slot * self._stride
        return np.ndarray((self.height, self.width, 3), np.uint8, self.shm.buf, off)

    def mask(self, slot: int) -> np.ndarray:
        """The ``(H, W)`` bool lamp-mask view of ``slot``."""
        off = slot * self._stride + self._rgb
        return np.ndarray((self.height, self.width), np.bool_, self.shm.buf, off)

    def close(self) -> None:
        """Detach (and, in the owner, unlink) the block; safe to call twice."""
        shm, self.shm = getattr(self, "shm", None), None
        if shm is None:
            return
        shm.close()
        if self.owner:
            try:
                shm.unlink()
            except FileNotFoundError:
                pass


class PendingFrame:
    """A frame a render worker is drawing: :meth:`result` waits for it.

    Attributes:
        seq: the frame's number in its worker's stream.
        t_s: its capture time [s].
    """

    def __init__(self, seq: int, t_s: float, fetch: Callable[[int], Frame]) -> None:
        self.seq, self.t_s, self._fetch = seq, t_s, fetch
        self._frame: Optional[Frame] = None

    @property
    def done(self) -> bool:
        return self._frame is not None

    def result(self) -> Frame:
        """The frame (its own copy of the pixels), once the worker has drawn it."""
        if self._frame is None:
            self._frame = self._fetch(self.seq)
        return self._frame


FrameLike = Union[Frame, PendingFrame]


def materialize(frame: Optional[FrameLike]) -> Optional[Frame]:
    """The plain :class:`Frame` of a frame or a pending one (``None`` stays ``None``)."""
    return frame.result() if isinstance(frame, PendingFrame) else frame


class LocalFrames:
    """Frames rendered in this process by ``renderer`` (the sequential loop)."""

    def __init__(self, renderer: Renderer) -> None:
        self.renderer = renderer

    @property
    def renderer_name(self) -> str:
        return self.renderer.renderer_name

    def capture(
        self,
        vehicles: Iterable,
        around_xy: tuple[float, float],
        pose: Pose,
        t_s: float,
        tls_states: dict,
        ego_speed_mps: float,
        relevant_heads: list,
    ) -> Frame:
        """Mirror ``vehicles`` and render the frame at ``t_s`` [s] from ``pose`` (see :meth:`Renderer.capture`;
        a rig's :class:`~tlsim.render.multicam.RigRenderer` gives every camera's frame by name)."""
        self.renderer.sync(vehicles, around_xy=around_xy)
        return self.renderer.capture(pose, t_s, tls_states, ego_speed_mps, relevant_heads)

    def close(self) -> None:
        self.renderer.close()
