"""The renderer: pybullet view -> linear light with sky, haze and emissive lamps -> ISP -> frame + ground truth.

One :class:`Renderer` per process (it owns a pybullet connection). Per frame:

1. vehicles are mirrored from SUMO (:meth:`Renderer.sync`);
2. pybullet renders RGB and depth from the ego camera;
3. in linear light: sky where nothing was hit, haze by distance, scene light by the time of day;
4. each lamp is lit or dark from its link's SUMO state; lit lamps emit (modulated by LED PWM
   flicker over the exposure window), splatted with sub-pixel coverage and depth-tested, so
   occluders hide them; at night vehicle head- and tail-lights emit too;
5. the ISP applies glare, exposure/gain, bloom, blur, motion blur, noise, tone curve, JPEG;
6. ground truth per head: box, state, visibility from the depth buffer, distance, flags.
"""

from __future__ import annotations

import math
import threading
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from typing import Iterable, Optional, Sequence

import cv2
import numpy as np

from tlsim.hdmap.map import HDMap
from tlsim.hdmap.model import SignalHead
from tlsim.render import groundtruth as gt
from tlsim.render.backend import PybulletScene, RendererName
from tlsim.render.camera import Camera, Pose
from tlsim.render.conditions import realise
from tlsim.render.exposure import ExposureSample
from tlsim.render.isp import Isp, IspParams, noise_seed, standard_normal, sun_in_view
from tlsim.render.lamps import LAMP_RGB, LENS_RGB, flicker_fraction, lamp_outline, lit_lamps
from tlsim.render.world import LampGeometry, build_layout
from tlsim.scenes.schema import Conditions, Occluder

_SUPERSAMPLE = 4


@dataclass
class Frame:
    """One camera frame.

    Attributes:
        image: ``(H, W, 3)`` uint8 RGB after the ISP.
        t_s: simulation time [s].
        pose: the vehicle pose the camera was at.
        exposure: exposure time, EV and gain of the frame.
        lights: ground truth of every head in view.
        lamp_mask: ``(H, W)`` bool, pixels of lit lamps (after occlusion).
        camera: the rig camera's name (``wide`` for a single camera).
    """

    image: np.ndarray
    t_s: float
    pose: Pose
    exposure: ExposureSample
    lights: list[gt.HeadTruth] = field(default_factory=list)
    lamp_mask: Optional[np.ndarray] = None
    camera: str = "wide"


class Renderer:
    """Renders the ego camera of one scene.

    Args:
        hdmap: the scene's map (roads, heads).
        conditions: the scene's sensing conditions.
        occluders: static occluders from ``scene.yaml``.
        seed: seeds the world layout, per-head LED phases, the exposure walk and sensor noise.
        camera: the shared camera model (default 640x384, 40 deg).
        renderer: ``auto`` (EGL if it loads, else TinyRenderer), ``egl`` or ``tiny``.
        isp_params: ISP settings; JPEG quality comes from ``conditions``.
        share: another camera's renderer of the same car, whose pybullet world, layout and LED
            phases this one uses (see :class:`RigRenderer`); that renderer closes the world.
        sensor_salt: with ``share``, salts this camera's sensor stream (exposure walk, noise).
        world: a pybullet world left by an earlier episode of this process (a render worker's),
            rebuilt for this one (:meth:`PybulletScene.rebuild`: the same frames as a new one);
            its owner closes it. ``renderer`` is then the world's.
    """

    def __init__(
        self,
        hdmap: HDMap,
        conditions: Conditions = Conditions(),
        occluders: Sequence[Occluder] = (),
        *,
        seed: int = 0,
        camera: Optional[Camera] = None,
        renderer: RendererName = "auto",
        isp_params: Optional[IspParams] = None,
        share: Optional["Renderer"] = None,
        sensor_salt: int = 0,
        world: Optional[PybulletScene] = None,
    ) -> None:
        self.hdmap = hdmap
        self.camera = camera or Camera()
        self.conditions = realise(conditions)
        self._owns_backend = share is None
        self._closes_backend = share is None and world is None
        if share is None:
            self.layout = build_layout(hdmap, tuple(occluders), seed=seed)
            if world is None:
                self.backend = PybulletScene(self.layout, self.camera, renderer)
            else:
                world.rebuild(self.layout, self.camera)
                self.backend = world
            self.rng = np.random.default_rng(seed + 7919)
            self.led_phase = {h.id: float(self.rng.random()) for h in hdmap.heads}
            # Real PWM drivers are not locked to the camera: each head runs a little off nominal.
            self.led_hz = {
                h.id: self.conditions.pwm_hz * float(1.0 + 0.02 * (2 * self.rng.random() - 1)) for h in hdmap.heads
            }
        else:
            # Another camera of the same car: the world and its LEDs are the first camera's; the
            # sensor (exposure walk, noise) is its own, so adding it leaves the first camera's frames as they were.
            self.layout, self.backend = share.layout, share.backend
            self.led_phase, self.led_hz = share.led_phase, share.led_hz
            self.rng = np.random.default_rng([seed + 7919, sensor_salt])
        base = isp_params or IspParams()
        self.isp = Isp(replace(base, jpeg_quality=self.conditions.jpeg_quality))
        self._exposure: Optional[ExposureSample] = None
        self._vehicles: list = []
        self._sky: Optional[np.ndarray] = None
        self._lut: Optional[np.ndarray] = None
        # Static per-head geometry, computed once: housing corners, lamp centres, lit-area outlines.
        self._corners = {hid: head.corners() for hid, head in self.layout.heads.items()}
        self._lamp_centers = {hid: np.array([l.center for l in lamps]) for hid, lamps in self.layout.lamps.items()}
        self._outlines: dict[tuple[str, int, str], np.ndarray] = {}
        # draws each frame's sensor-noise field while pybullet renders (OpenCV releases the GIL)
        self._noise_worker: Optional[ThreadPoolExecutor] = None

    @property
    def renderer_name(self) -> str:
        return self.backend.renderer_name

    def close(self) -> None:
        if self._closes_backend:
            self.backend.close()
        if self._noise_worker is not None:
            self._noise_worker.shutdown(wait=True)
            self._noise_worker = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def sync(self, vehicles: Iterable, around_xy: Optional[tuple[float, float]] = None) -> None:
        """Mirror SUMO vehicles (``VehicleState``s) into the scene.

        A renderer that shares another's world only records them (for their lights at night):
        the world's owner moves them.
        """
        self._vehicles = list(vehicles)
        if self._owns_backend:
            self.backend.sync_vehicles(self._vehicles, around_xy)

    # ------------------------------------------------------------------ the frame
    def capture(
        self,
        pose: Pose,
        t_s: float,
        tls_states: dict[str, str],
        ego_speed_mps: float = 0.0,
        relevant_heads: Iterable[str] = (),
    ) -> Frame:
        """Render the frame at ``t_s`` [s] from vehicle ``pose``.

        Args:
            tls_states: SUMO state string per traffic light (``TrafficSession.all_tls_states()``).
            ego_speed_mps: ego speed [m/s] (motion blur).
            relevant_heads: ids of the heads that govern the ego's lane (from the HD map).
        """
        exp = self._advance_exposure(t_s)
        normal = self._noise_ahead()
        cap = self.backend.capture(pose, self.camera)
        lin = self._base_light(cap.rgb, cap.depth_m)
        h, w = cap.depth_m.shape
        lamp_mask = np.zeros((h, w), bool)
        lamp_colors = np.zeros((h, w, 3), np.float32)
        cam_xy = self.camera.camera_position_world(pose)[:2]
        reach = gt.label_range_m(self.camera)
        heads = [self.layout.heads[hd.id] for hd in self.hdmap.heads_within(cam_xy[0], cam_xy[1], reach)]
        views = gt.head_views(self.camera, pose, heads, self._corners, reach)
        in_view = {v.head_id for v in views}
        dark_by_flicker = self._light_heads(
            lin,
            cap.depth_m,
            pose,
            [hd for hd in heads if hd.id in in_view],
            tls_states,
            t_s,
            exp,
            lamp_mask,
            lamp_colors,
        )
        if self.conditions.illumination < 0.3:
            self._vehicle_lights(lin, cap.depth_m, pose)
        sun_uv, sun_strength = self._sun(pose, cap.depth_m)
        image = self.isp.process(
            lin,
            rng=self.rng,
            lamp_mask=lamp_mask,
            lamp_colors=lamp_colors,
            ev=exp.ev,
            gain_db=exp.gain_db,
            exposure_s=exp.exposure_s,
            ego_speed_mps=ego_speed_mps,
            sun_uv=sun_uv,
            sun_strength=sun_strength,
            normal=normal.result(),
        )
        relevant = set(relevant_heads)
        lights = []
        for view in views:
            truth = self._head_truth(
                view,
                cap.depth_m,
                pose,
                self._signal_char(self.layout.heads[view.head_id], tls_states),
                t_s,
                ego_speed_mps,
                exp.exposure_s,
                flickered_dark=dark_by_flicker.get(view.head_id, False),
                relevant=view.head_id in relevant,
            )
            if truth is not None:
                lights.append(truth)
        return Frame(image, t_s, pose, exp, lights, lamp_mask)

    # ------------------------------------------------------------------ pieces
    def _advance_exposure(self, t_s: float) -> ExposureSample:
        """The auto-exposure state at ``t_s`` [s]: started on the first frame, stepped by the time since the last."""
        exposure = self.conditions.exposure
        if self._exposure is None:
            self._exposure = exposure.start(self.rng, t_s)
        else:
            self._exposure = exposure.step(self._exposure, max(t_s - self._exposure.t_s, 0.0), self.rng)
        return self._exposure

    def _noise_ahead(self) -> Future:
        """Start drawing the frame's sensor-noise field on the worker thread.

        The next draw from ``rng`` is the noise seed the ISP would take, and the field needs nothing
        else. Returns once the worker is inside OpenCV (which releases the GIL), so that the draw
        overlaps pybullet's render (which holds it).
        """
        if self._noise_worker is None:
            self._noise_worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="tlsim-noise")
        k = self.camera.intrinsics
        started = threading.Event()
        future = self._noise_worker.submit(_noise_field, noise_seed(self.rng), (k.height_px, k.width_px, 3), started)
        started.wait(0.05)
        return future

    @staticmethod
    def _signal_char(head: SignalHead, tls_states: dict[str, str]) -> str:
        """The head's SUMO signal character; ``O`` (off) for a light SUMO does not report."""
        return tls_states.get(head.tls_id, "O")[head.link_index] if head.tls_id in tls_states else "O"

    def _light_heads(
        self,
        lin: np.ndarray,
        depth_m: np.ndarray,
        pose: Pose,
        heads: Sequence[SignalHead],
        tls_states: dict[str, str],
        t_s: float,
        exp: ExposureSample,
        lamp_mask: np.ndarray,
        lamp_colors: np.ndarray,
    ) -> dict[str, bool]:
        """Splat every lamp of the ``heads`` in view into linear light ``lin``: lit ones emit, dark ones show their lens.

        Lit lamps also mark ``lamp_mask`` and ``lamp_colors`` for the ISP's bloom. Returns, per head
        id, whether LED flicker left a lit lamp (almost) dark over the exposure window at ``t_s`` [s].
        """
        cond = self.conditions
        dark_by_flicker: dict[str, bool] = {}
        for head in heads:
            lit = lit_lamps(self._signal_char(head, tls_states), t_s)
            dark = False
            # one PWM driver per head: the same emitted fraction for each of its lit lamps
            frac = 1.0
            if cond.flicker and any(lit):
                frac = flicker_fraction(exp.exposure_s, t_s, self.led_phase[head.id], self.led_hz[head.id], cond.duty)
            for lamp, on in zip(self.layout.lamps[head.id], lit):
                k = lamp.color_index
                if on:
                    dark = dark or frac < gt.FLICKER_DARK_BELOW
                    # a lamp almost off over the exposure would not bloom: keep it out of the mask
                    self._splat_lamp(
                        lin,
                        depth_m,
                        pose,
                        self._outline(lamp, head.arrow),
                        LAMP_RGB[k] * cond.lamp_radiance * frac,
                        lamp_mask if frac > 0.05 else None,
                        lamp_colors,
                        k,
                    )
                else:
                    radiance = LENS_RGB[k] * max(cond.illumination, 0.05)
                    self._splat_lamp(lin, depth_m, pose, self._outline(lamp, "none"), radiance, None, None, k)
            dark_by_flicker[head.id] = dark
        return dark_by_flicker

    def _head_truth(
        self,
        view: gt.HeadView,
        depth_m: np.ndarray,
        pose: Pose,
        signal_char: str,
        t_s: float,
        ego_speed_mps: float,
        exposure_s: float,
        *,
        flickered_dark: bool,
        relevant: bool,
    ) -> Optional[gt.HeadTruth]:
        """Ground truth of one head in view, or None when the depth buffer shows none of its box.

        Args:
            signal_char: the head's SUMO signal character at ``t_s`` [s].
            ego_speed_mps: ego speed [m/s] and ``exposure_s`` the exposure time [s] (motion blur).
            flickered_dark: LED flicker left a lit lamp of the head dark (from the lamp pass).
            relevant: the head governs the ego's lane.
        """
        head = self.layout.heads[view.head_id]
        vis, vis_px, area = gt.visibility(view, depth_m)
        if area == 0:
            return None
        state = gt.visible_state(signal_char, t_s)
        s4, s6 = gt.state_labels(state)
        in_frame = gt.lamps_in_view(self.camera, pose, self._lamp_centers[head.id])
        bw = float(view.box[2] - view.box[0])
        blur = gt.motion_blur_px(self.camera, view.center_uv, view.depth_m, ego_speed_mps, exposure_s)
        return gt.HeadTruth(
            head_id=head.id,
            box=tuple(float(v) for v in view.box),
            state=s4,
            state6=s6,
            visibility=vis,
            distance_m=view.distance_m,
            occluded=vis < gt.OCCLUDED_BELOW,
            truncated=view.truncated,
            blurred=blur > gt.BLURRED_ABOVE_PX,
            small=bw < gt.SMALL_BELOW_PX,
            flickered_dark=flickered_dark,
            relevant=relevant,
            arrow=head.arrow,
            visible_px=vis_px,
            area_px=area,
            lamps_in_view=in_frame,
            state_seen=gt.state_seen(state, in_frame),
        )

    def _base_light(self, rgb: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
        cond = self.conditions
        h, w = depth_m.shape
        if self._sky is None or self._sky.shape[:2] != (h, w):
            horizon = max(self.camera.intrinsics.cy, 1.0)
            t = np.clip(np.arange(h, dtype=np.float32) / horizon, 0.0, 1.0)[:, None, None]
            # C-contiguous: cv2 copies strided (broadcast) inputs first, which cost 4 ms a pass
            sky = np.broadcast_to(cond.sky_zenith * (1 - t) + cond.sky_horizon * t, (h, w, 3))
            self._sky = np.ascontiguousarray(sky, dtype=np.float32)
        if self._lut is None:
            self._lut = (np.arange(256, dtype=np.float32) / 255.0) ** 2.2 * np.float32(cond.illumination)
        lin = cv2.LUT(np.ascontiguousarray(rgb), self._lut)
        # Aerial perspective: blend towards the sky with distance; sky pixels (infinite depth)
        # get fog = 0, i.e. exactly the sky gradient, with no separate masking pass.
        fog = cv2.exp(cv2.min(depth_m, 1e4) * np.float32(-1.0 / cond.haze_m))
        fog3 = cv2.merge((fog, fog, fog))
        # sky + (lin - sky) * fog, in place in ``lin``
        cv2.subtract(lin, self._sky, dst=lin)
        cv2.multiply(lin, fog3, dst=lin)
        return cv2.add(self._sky, lin, dst=lin)

    def _outline(self, lamp: LampGeometry, arrow: str) -> np.ndarray:
        """The lit-area outline of a head's lamp (static, so computed once)."""
        key = (lamp.head_id, lamp.color_index, arrow)
        outline = self._outlines.get(key)
        if outline is None:
            outline = self._outlines[key] = lamp_outline(lamp.center, lamp.normal, lamp.radius_m, arrow)
        return outline

    def _splat_lamp(self, lin, depth_m, pose, outline, radiance, mask, colors, k) -> None:
        """Composite one lamp's lit (or dark-lens) area, ``outline (N, 3)`` in the world, with sub-pixel
        coverage and a depth test."""
        uv, depth, front = self.camera.project(outline, pose)
        if not front.all():
            return
        h, w = depth_m.shape
        (u_min, v_min), (u_max, v_max) = uv.min(axis=0), uv.max(axis=0)
        x0, y0 = int(math.floor(u_min)) - 1, int(math.floor(v_min)) - 1
        x1, y1 = int(math.ceil(u_max)) + 2, int(math.ceil(v_max)) + 2
        if x1 <= 0 or y1 <= 0 or x0 >= w or y0 >= h:
            return
        s = _SUPERSAMPLE
        patch = np.zeros(((y1 - y0) * s, (x1 - x0) * s), np.float32)
        pts = np.round((uv - [x0, y0]) * s * 16).astype(np.int32)
        cv2.fillPoly(patch, [pts], 1.0, lineType=cv2.LINE_AA, shift=4)
        cover = cv2.resize(patch, (x1 - x0, y1 - y0), interpolation=cv2.INTER_AREA)
        cx0, cy0, cx1, cy1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        cover = cover[cy0 - y0 : cy1 - y0, cx0 - x0 : cx1 - x0]
        visible = depth_m[cy0:cy1, cx0:cx1] >= float(depth.min()) - 0.3
        alpha = (cover * visible)[:, :, None]
        if not alpha.any():
            return
        region = lin[cy0:cy1, cx0:cx1]
        region[:] = region * (1 - alpha) + np.asarray(radiance, np.float32) * alpha
        if mask is not None:
            hit = alpha[:, :, 0] > 0.2
            mask[cy0:cy1, cx0:cx1] |= hit
            colors[cy0:cy1, cx0:cx1][hit] = LAMP_RGB[k]

    def _vehicle_lights(self, lin: np.ndarray, depth_m: np.ndarray, pose: Pose) -> None:
        """Head- and tail-lights of nearby vehicles as small emissive discs (night and dusk)."""
        cam = self.camera.camera_position_world(pose)
        for v in self._vehicles:
            if math.hypot(v.x_m - cam[0], v.y_m - cam[1]) > 150.0:
                continue
            fwd = np.array([math.cos(v.yaw_rad), math.sin(v.yaw_rad), 0.0])
            side = np.array([-fwd[1], fwd[0], 0.0])
            front = np.array([v.x_m, v.y_m, 0.0])
            rear = front - fwd * v.length_m
            for base, normal, rgb, z in (
                (front + fwd * 0.02, fwd, (1.6, 1.5, 1.2), 0.7),
                (rear - fwd * 0.02, -fwd, (0.9, 0.02, 0.01), 0.9),
            ):
                if float(np.dot(normal, cam - base)) <= 0:
                    continue
                for lat in (-1.0, 1.0):
                    c = base + side * lat * (0.5 * v.width_m - 0.3) + np.array([0, 0, z])
                    self._splat_lamp(lin, depth_m, pose, lamp_outline(c, normal, 0.1, "none"), rgb, None, None, 0)

    def _sun(self, pose: Pose, depth_m: np.ndarray) -> tuple[Optional[tuple[float, float]], float]:
        cond = self.conditions
        if cond.sun_elevation_rad <= 0.0:
            return None, 0.0
        rot, _ = self.camera.world_from_camera(pose)
        sun_uv, strength = sun_in_view(rot.T @ cond.sun_dir_world, self.camera.intrinsics)
        if sun_uv is None:
            return None, 0.0
        u, v = int(sun_uv[0]), int(sun_uv[1])
        h, w = depth_m.shape
        if 0 <= u < w and 0 <= v < h and np.isfinite(depth_m[v, u]):
            strength *= 0.15  # the sun is behind a building or a vehicle
        # The sun stays bright against a scene that dims at sunset; only deep twilight fades it.
        return sun_uv, strength * min(1.0, 4.0 * cond.illumination)


def _noise_field(seed: int, shape: tuple[int, int, int], started: threading.Event) -> np.ndarray:
    started.set()  # the caller may go on: the draw below runs in OpenCV, without the GIL
    return standard_normal(seed, shape)
