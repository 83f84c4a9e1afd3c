"""The pybullet side of rendering: the only importer of pybullet in tlsim.

One :class:`PybulletScene` per process holds a DIRECT connection, the static world as
merged meshes, and a pool of vehicle bodies that mirror SUMO each frame. ``capture``
returns the RGB image and the metric depth buffer; lamp emission, exposure and ground
truth are computed from them in numpy (see :mod:`tlsim.render.renderer`).

Renderers: ``egl`` (pybullet's eglRenderer plugin over Mesa's software rasterizer, or a
GPU) and ``tiny`` (TinyRenderer, CPU). Measured on this 2-core machine at 640x384 without a
segmentation mask: EGL about 17 ms on cross4 (with the plugin's shadow map cut to 1024 texels,
see :mod:`tlsim.render.egl_shadow`; 27 ms with its own 4096), TinyRenderer about 54 ms per frame
on a simple scene, so ``auto`` picks EGL when the plugin loads and falls back to TinyRenderer.
"""

from __future__ import annotations

import math
import os
import pkgutil
import shutil
import sys
import tempfile
import zlib
from dataclasses import dataclass
from typing import Iterable, Literal, Optional

import cv2
import numpy as np

from tlsim.errors import TlsimError
from tlsim.render.camera import TINY_RENDERER_OFFSET_PX, Camera, Pose
from tlsim.render.egl_shadow import small_shadow_map
from tlsim.render.world import MATERIALS, WorldLayout

RendererName = Literal["auto", "egl", "tiny"]

#: Car paint colours (sRGB 0..1); a vehicle's colour is a stable hash of its id.
PAINT = [
    (0.75, 0.75, 0.78),
    (0.12, 0.12, 0.13),
    (0.55, 0.05, 0.05),
    (0.10, 0.20, 0.45),
    (0.85, 0.85, 0.86),
    (0.35, 0.36, 0.38),
    (0.20, 0.33, 0.22),
    (0.62, 0.52, 0.35),
]
GLASS = (0.08, 0.10, 0.13)
HIDDEN_Z = -60.0


class _quiet_stdout:
    """Silence C-level stdout and stderr (the EGL plugin prints its GL strings) for a block."""

    def __enter__(self):
        sys.stdout.flush()
        sys.stderr.flush()
        self._saved = [os.dup(1), os.dup(2)]
        self._null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(self._null, 1)
        os.dup2(self._null, 2)
        return self

    def __exit__(self, *exc):
        for fd, saved in zip((1, 2), self._saved):
            os.dup2(saved, fd)
            os.close(saved)
        os.close(self._null)


def _pb():
    import pybullet  # lazy: it prints a build banner and loads the engine; only rendering processes need it

    return pybullet


@dataclass(frozen=True)
class Capture:
    """One rendered view: ``rgb (H, W, 3)`` uint8 and ``depth_m (H, W)`` along the optical axis (inf = sky)."""

    rgb: np.ndarray
    depth_m: np.ndarray


class PybulletScene:
    """pybullet connection, static world and vehicle pool.

    Args:
        layout: the static world.
        camera: the shared camera model.
        renderer: ``auto``, ``egl`` or ``tiny``.
        near_m, far_m: clip planes [m].
    """

    def __init__(
        self,
        layout: WorldLayout,
        camera: Camera,
        renderer: RendererName = "auto",
        near_m: float = 0.5,
        far_m: float = 600.0,
    ) -> None:
        p = _pb()
        self.camera = camera
        self.near_m, self.far_m = near_m, far_m
        self.client = p.connect(p.DIRECT)
        if self.client < 0:
            raise TlsimError("pybullet could not open a DIRECT connection", "check the pybullet installation")
        self.renderer_name = "tiny"
        self._plugin = -1
        self._plugin_path: Optional[str] = None
        if renderer in ("auto", "egl"):
            self._plugin = self._load_egl()
            if self._plugin >= 0:
                self.renderer_name = "egl"
            elif renderer == "egl":
                self.close()
                raise TlsimError(
                    "pybullet's EGL renderer plugin did not load",
                    "install Mesa's libegl1 and libgl1-mesa-dri, or use renderer: tiny",
                )
        with _quiet_stdout():
            self._build_static(layout)
        self._pool: dict[tuple, list[int]] = {}
        self._assigned: dict[str, int] = {}
        self._body_key: dict[int, tuple] = {}
        self._shapes: dict[tuple, int] = {}
        self._warm = False
        self._projections: dict = {}

    def _load_egl(self) -> int:
        p = _pb()
        loader = pkgutil.get_loader("eglRenderer")
        if loader is None:
            return -1
        self._plugin_path = loader.get_filename()
        try:
            with _quiet_stdout():
                return p.loadPlugin(self._plugin_path, "_eglRendererPlugin", physicsClientId=self.client)
        except Exception:
            return -1

    def close(self) -> None:
        """Disconnect; safe to call twice."""
        p = _pb()
        if self.client is not None and self.client >= 0:
            try:
                with _quiet_stdout():
                    if self._plugin >= 0:
                        p.unloadPlugin(self._plugin, physicsClientId=self.client)
                    p.disconnect(self.client)
            except Exception:
                pass
            self.client = -1

    # ------------------------------------------------------------------ static world
    def _build_static(self, layout: WorldLayout) -> None:
        # Meshes go through OBJ files: the EGL plugin cannot convert meshes given as vertex
        # lists ("issue extracting mesh from COLLADA/STL file"), both renderers load files.
        p = _pb()
        self.static_bodies = []
        # pybullet caches every file it loads, by path, for the life of the process; each world's
        # meshes get fresh temporary paths, so the cache would keep every episode's meshes.
        p.setPhysicsEngineParameter(enableFileCaching=0, physicsClientId=self.client)
        folder = tempfile.mkdtemp(prefix="tlsim-world-")
        try:
            for material, mesh in layout.meshes.items():
                if mesh.empty:
                    continue
                verts, tris = mesh.arrays()
                path = f"{folder}/{material}.obj"
                with open(path, "w") as fh:
                    fh.write("".join(f"v {x:.3f} {y:.3f} {z:.3f}\n" for x, y, z in verts))
                    fh.write("".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in tris))
                vs = p.createVisualShape(
                    p.GEOM_MESH, fileName=path, rgbaColor=[*MATERIALS[material], 1.0], physicsClientId=self.client
                )
                if vs < 0:
                    raise TlsimError(f"pybullet could not load the {material} mesh", "report this as a bug")
                body = p.createMultiBody(baseVisualShapeIndex=vs, physicsClientId=self.client)
                p.changeVisualShape(body, -1, specularColor=[0.0, 0.0, 0.0], physicsClientId=self.client)
                self.static_bodies.append(body)
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    def rebuild(self, layout: WorldLayout, camera: Camera) -> None:
        """Show ``layout`` on this connection instead of the current world (the next episode in a worker).

        The simulation is reset and the world loaded as a new scene loads it, so the frames are a
        new scene's to the bit (the GL renderer draws coplanar faces in load order). Keeping the
        connection and its EGL plugin costs less than a new one: the plugin keeps part of every
        world given to it for the life of the process, and less of it this way.
        """
        p = _pb()
        self.camera = camera
        p.resetSimulation(physicsClientId=self.client)
        self._pool.clear()
        self._assigned.clear()
        self._body_key.clear()
        self._shapes.clear()
        with _quiet_stdout():
            self._build_static(layout)

    # ------------------------------------------------------------------ vehicles
    def _vehicle_shape(self, kind: str, length: float, width: float, height: float, paint: int) -> int:
        key = (kind, round(length, 2), round(width, 2), round(height, 2), paint)
        if key in self._shapes:
            return self._shapes[key]
        p = _pb()
        color = [*PAINT[paint], 1.0]
        glass = [*GLASS, 1.0]
        dark = [0.05, 0.05, 0.05, 1.0]
        L, W, H = length, width, height
        if kind == "truck":
            parts = [
                ((0.5 * L - 1.25, 0, 1.55), (1.15, 0.5 * W, 1.35), [0.55, 0.12, 0.10, 1.0]),
                ((0.5 * L - 1.25, 0, 2.35), (1.2, 0.5 * W - 0.05, 0.45), glass),
                ((-1.3, 0, 0.9 + 0.5 * (H - 0.9)), (0.5 * L - 1.3, 0.5 * W, 0.5 * (H - 0.9)), color),
                ((0, 0, 0.45), (0.5 * L - 0.2, 0.5 * W - 0.1, 0.4), dark),
            ]
        elif kind == "bus":
            parts = [
                ((0, 0, 0.35 + 0.5 * (H - 0.35)), (0.5 * L, 0.5 * W, 0.5 * (H - 0.35)), color),
                ((0, 0, 0.62 * H), (0.5 * L - 0.3, 0.5 * W + 0.01, 0.17 * H), glass),
                ((0, 0, 0.2), (0.5 * L - 0.4, 0.5 * W - 0.1, 0.2), dark),
            ]
        else:  # car, van and anything else
            low = 0.55 if kind == "van" else 0.5
            parts = [
                ((0, 0, 0.2 + 0.5 * low * H), (0.5 * L, 0.5 * W, 0.5 * low * H), color),
                (
                    (-0.05 * L, 0, 0.2 + low * H + 0.5 * (1 - low) * H - 0.1),
                    ((0.5 if kind == "van" else 0.3) * L, 0.5 * W - 0.08, 0.5 * (1 - low) * H - 0.1),
                    glass,
                ),
                ((0, 0, 0.15), (0.5 * L - 0.3, 0.5 * W - 0.05, 0.15), dark),
            ]
        vs = p.createVisualShapeArray(
            shapeTypes=[p.GEOM_BOX] * len(parts),
            halfExtents=[list(pt[1]) for pt in parts],
            visualFramePositions=[list(pt[0]) for pt in parts],
            rgbaColors=[pt[2] for pt in parts],
            physicsClientId=self.client,
        )
        self._shapes[key] = vs
        return vs

    def sync_vehicles(
        self, vehicles: Iterable, around_xy: Optional[tuple[float, float]] = None, radius_m: float = 300.0
    ) -> int:
        """Place a body for every vehicle (within ``radius_m`` of ``around_xy``); hide the rest. Returns the count."""
        p = _pb()
        wanted = {}
        for v in vehicles:
            if around_xy is not None and math.hypot(v.x_m - around_xy[0], v.y_m - around_xy[1]) > radius_m:
                continue
            wanted[v.id] = v
        for vid in list(self._assigned):
            if vid not in wanted:
                body = self._assigned.pop(vid)
                self._pool[self._body_key[body]].append(body)
                p.resetBasePositionAndOrientation(body, [0, 0, HIDDEN_Z], [0, 0, 0, 1], physicsClientId=self.client)
        for vid, v in wanted.items():
            kind = (
                v.type_id
                if v.type_id in ("car", "van", "truck", "bus")
                else (
                    "truck"
                    if v.vclass == "truck"
                    else "bus"
                    if v.vclass in ("bus", "coach")
                    else "van"
                    if v.vclass == "delivery"
                    else "car"
                )
            )
            paint = zlib.crc32(vid.encode()) % len(PAINT)
            key = (kind, round(v.length_m, 2), round(v.width_m, 2), round(v.height_m, 2), paint)
            body = self._assigned.get(vid)
            if body is None:
                free = self._pool.setdefault(key, [])
                if free:
                    body = free.pop()
                else:
                    shape = self._vehicle_shape(kind, v.length_m, v.width_m, v.height_m, paint)
                    body = p.createMultiBody(
                        baseVisualShapeIndex=shape, basePosition=[0, 0, HIDDEN_Z], physicsClientId=self.client
                    )
                    # The GL renderer's default specular makes white hot spots on flat boxes.
                    p.changeVisualShape(body, -1, specularColor=[0.05, 0.05, 0.05], physicsClientId=self.client)
                    self._body_key[body] = key
                self._assigned[vid] = body
            cx, cy = v.center_xy
            quat = p.getQuaternionFromEuler([0.0, 0.0, v.yaw_rad])
            p.resetBasePositionAndOrientation(body, [cx, cy, v.z_m], quat, physicsClientId=self.client)
        return len(wanted)

    # ------------------------------------------------------------------ capture
    def projection(self, camera: Camera) -> list[float]:
        """OpenGL projection matrix of ``camera`` (cached per intrinsics)."""
        key = camera.intrinsics
        if key not in self._projections:
            offset = TINY_RENDERER_OFFSET_PX if self.renderer_name == "tiny" else (0.0, 0.0)
            self._projections[key] = camera.projection_matrix(self.near_m, self.far_m, offset_px=offset)
        return self._projections[key]

    def capture(self, pose: Pose, camera: Optional[Camera] = None) -> Capture:
        """Render the view of ``camera`` (default: the scene's camera) at vehicle ``pose``."""
        p = _pb()
        cam = camera if camera is not None else self.camera
        w, h = cam.intrinsics.width_px, cam.intrinsics.height_px
        renderer = p.ER_BULLET_HARDWARE_OPENGL if self.renderer_name == "egl" else p.ER_TINY_RENDERER
        if not self._warm:  # the EGL plugin prints its GL strings and sizes its shadow map on the first render
            with _quiet_stdout(), small_shadow_map(self._plugin_path if self.renderer_name == "egl" else None):
                p.getCameraImage(8, 8, renderer=renderer, physicsClientId=self.client)
            self._warm = True
        out = p.getCameraImage(
            w,
            h,
            viewMatrix=cam.view_matrix(pose),
            projectionMatrix=self.projection(cam),
            renderer=renderer,
            flags=p.ER_NO_SEGMENTATION_MASK,
            shadow=0,
            lightDirection=[0.4, -0.3, 1.0],
            lightAmbientCoeff=0.55,
            lightDiffuseCoeff=0.5,
            lightSpecularCoeff=0.02,
            physicsClientId=self.client,
        )
        # a contiguous RGB copy: cv2 and numpy passes over a strided RGBA view are several times slower
        rgb = cv2.cvtColor(np.asarray(out[2], dtype=np.uint8).reshape(h, w, 4), cv2.COLOR_RGBA2RGB)
        zbuf = np.asarray(out[3], dtype=np.float32).reshape(h, w)
        n, f = self.near_m, self.far_m
        # metric depth f n / (f - (f - n) z) in float32, in one buffer
        depth = np.multiply(zbuf, np.float32(f - n))
        np.subtract(np.float32(f), depth, out=depth)
        with np.errstate(divide="ignore"):
            np.divide(np.float32(f * n), depth, out=depth)
        depth[zbuf >= 0.99999] = np.inf
        return Capture(rgb, depth)
