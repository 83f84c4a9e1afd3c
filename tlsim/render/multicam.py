"""Every camera of a rig rendered from one pybullet world: :class:`RigRenderer`.

Each camera has its own :class:`~tlsim.render.renderer.Renderer` (its own exposure walk, sensor
noise and ground truth, through its own camera model); they share the world, its vehicles and the
LED phases of its heads. The first camera's renderer owns the world, and its frames are the same
with or without the other cameras: its random stream is the single-camera renderer's, and the
others draw from streams salted by their names.
"""

from __future__ import annotations

import zlib
from typing import Iterable, Optional, Sequence

from tlsim.hdmap.map import HDMap
from tlsim.render.backend import RendererName
from tlsim.render.camera import Pose
from tlsim.render.isp import IspParams
from tlsim.render.renderer import Frame, Renderer
from tlsim.render.rig import Rig
from tlsim.scenes.schema import Conditions, Occluder


def sensor_salt(camera_name: str) -> int:
    """A camera's stable salt for its sensor stream (the same in every process and run)."""
    return zlib.crc32(camera_name.encode("utf-8"))


class RigRenderer:
    """Renders the cameras of ``rig`` (arguments as :class:`~tlsim.render.renderer.Renderer`'s)."""

    def __init__(
        self,
        hdmap: HDMap,
        conditions: Conditions,
        occluders: Sequence[Occluder] = (),
        *,
        rig: Rig,
        seed: int = 0,
        renderer: RendererName = "auto",
        isp_params: Optional[IspParams] = None,
    ) -> None:
        self.rig = rig
        first, *rest = rig.cameras
        owner = Renderer(
            hdmap, conditions, occluders, seed=seed, camera=first.camera, renderer=renderer, isp_params=isp_params
        )
        self.renderers = {first.name: owner}
        try:
            for cam in rest:
                self.renderers[cam.name] = Renderer(
                    hdmap,
                    conditions,
                    occluders,
                    seed=seed,
                    camera=cam.camera,
                    isp_params=isp_params,
                    share=owner,
                    sensor_salt=sensor_salt(cam.name),
                )
        except BaseException:
            self.close()
            raise

    @property
    def renderer_name(self) -> str:
        return next(iter(self.renderers.values())).renderer_name

    def sync(self, vehicles: Iterable, around_xy: Optional[tuple[float, float]] = None) -> None:
        vehicles = list(vehicles)
        for r in self.renderers.values():
            r.sync(vehicles, around_xy)

    def capture(
        self,
        pose: Pose,
        t_s: float,
        tls_states: dict[str, str],
        ego_speed_mps: float = 0.0,
        relevant_heads: Iterable[str] = (),
        cameras: Optional[Sequence[str]] = None,
    ) -> dict[str, Frame]:
        """One frame per camera (of ``cameras``, default all) at ``t_s`` [s], by camera name.

        A camera left out of a step does not advance its exposure walk or noise stream: a stream
        is a function of the frames it took.
        """
        relevant = tuple(relevant_heads)
        out = {}
        for name in cameras if cameras is not None else self.rig.names:
            frame = self.renderers[name].capture(pose, t_s, tls_states, ego_speed_mps, relevant)
            frame.camera = name
            out[name] = frame
        return out

    def close(self) -> None:
        # the sharing renderers first: the owner closes the world they draw in
        for r in reversed(list(self.renderers.values())):
            r.close()

    def __enter__(self) -> "RigRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
