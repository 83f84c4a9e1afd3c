"""Image signal processor: turns a linear-light float render into the uint8 frame a camera delivers.

Units
-----
Images here are float32 ``(H, W, 3)`` RGB in *linear light*, where 1.0 is the sensor's full scale
at nominal exposure (255 DN after tone mapping). Values above 1.0 are light the sensor cannot hold;
bloom and clipping decide what they look like. Noise figures are standard deviations in DN of the
8-bit full scale (1 DN = 1/255).

Order in :meth:`Isp.process` (physical order of the camera):
sun glare (lens, scene light) -> exposure and gain -> bloom (saturation spill) -> optical blur ->
motion blur (during the exposure) -> sensor noise -> tone map (gamma, clip) -> JPEG.

All randomness comes from the ``numpy.random.Generator`` passed in: the same seed gives the same
frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from tlsim.errors import ConfigError
from tlsim.render.camera import CameraIntrinsics

# Re-exported: the exposure schedule and the LED flicker model are part of the camera model that
# callers reach as ``isp.X``.
from tlsim.render.exposure import EXPOSURE_MODES, ExposureSample, ExposureSchedule  # noqa: F401
from tlsim.render.flicker import (  # noqa: F401
    led_dark_frame_probability,
    led_lit_in_frame,
    led_on_fraction,
    led_visible_fraction,
)

# -- image stages ----------------------------------------------------------------------------


def _check_image(img: np.ndarray, name: str = "linear_rgb") -> np.ndarray:
    if not isinstance(img, np.ndarray) or img.ndim != 3 or img.shape[2] != 3:
        raise ConfigError(
            f"{name} has shape {getattr(img, 'shape', type(img).__name__)}, expected (H, W, 3)",
            "pass an RGB image array of shape (H, W, 3)",
        )
    if not np.issubdtype(img.dtype, np.floating):
        raise ConfigError(
            f"{name} has dtype {img.dtype}, expected float32 linear light",
            "convert with img.astype(np.float32) / 255 (and undo any gamma) before the ISP",
        )
    return img.astype(np.float32, copy=False)


def _check_mask(mask: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    if not isinstance(mask, np.ndarray) or mask.shape != shape or mask.dtype != np.bool_:
        raise ConfigError(
            f"lamp_mask is {getattr(mask, 'dtype', type(mask).__name__)} "
            f"{getattr(mask, 'shape', '')}, expected bool {shape}",
            "pass a boolean (H, W) mask of lit lamp pixels, or None",
        )
    return mask


def apply_exposure(linear_rgb: np.ndarray, ev: float, gain_db: float = 0.0) -> np.ndarray:
    """Scale by the light collected (``2**ev``) and the analog gain (``10**(gain_db/20)``)."""
    img = _check_image(linear_rgb)
    return img * np.float32(2.0**ev * 10.0 ** (gain_db / 20.0))


def bloom(
    img: np.ndarray,
    lamp_mask: np.ndarray | None = None,
    lamp_colors: np.ndarray | None = None,
    *,
    threshold: float = 1.0,
    strength: float = 0.3,
    radius_px: float = 4.0,
    spill: float = 0.3,
    inplace: bool = False,
) -> np.ndarray:
    """Saturation spill of overexposed lamps: white cores, halos in the lamp colour.

    Pixels whose brightest channel exceeds ``threshold`` (and, when given, lie in ``lamp_mask``):

    * core: a fraction ``spill`` of the light above ``threshold`` is added to every channel --
      charge overflowing into the neighbouring colour sites of the Bayer mosaic. One stop over
      only desaturates the lamp; at three stops (8x) every channel clips and the core is white;
    * halo: the light above ``threshold``, in the lamp's hue, spread by a two-lobe Gaussian
      (sigma ``radius_px`` and ``3 * radius_px`` [px]) and scaled by ``strength``; the lens scatter.

    Args:
        img: exposed linear image (H, W, 3).
        lamp_mask: (H, W) bool of lit lamp pixels; None lets every saturated pixel bloom.
        lamp_colors: halo hue, (3,) or (H, W, 3); None takes the hue from ``img`` itself.
        inplace: add the bloom to ``img`` itself instead of a copy.
    """
    img = _check_image(img, "img")
    h, w, _ = img.shape
    mask = None if lamp_mask is None else _check_mask(lamp_mask, (h, w))
    colors = None if lamp_colors is None else np.asarray(lamp_colors, dtype=np.float32)
    if colors is not None and colors.shape not in ((3,), (h, w, 3)):
        raise ConfigError(
            f"lamp_colors has shape {colors.shape}, expected (3,) or ({h}, {w}, 3)",
            "pass one RGB colour or one per pixel",
        )
    # sources lie inside the lamp mask: look for them in its bounding box only
    box = (0, h, 0, w) if mask is None else _bounding_box(mask)
    if box is None:
        return img
    r0, r1, c0, c1 = box
    source = _peak(img[r0:r1, c0:c1]) > threshold
    if mask is not None:
        source &= mask[r0:r1, c0:c1]
    rows, cols = np.nonzero(source.any(axis=1))[0] + r0, np.nonzero(source.any(axis=0))[0] + c0
    if len(rows) == 0:
        return img
    # work in the lamps' bounding box grown by 3 sigma of the wide lobe: lamps are a few
    # hundred pixels of a frame, and the halo is ~0 beyond that
    pad = int(math.ceil(9.0 * radius_px))
    v0, v1 = max(rows[0] - pad, 0), min(rows[-1] + pad + 1, h)
    u0, u1 = max(cols[0] - pad, 0), min(cols[-1] + pad + 1, w)
    crop = img[v0:v1, u0:u1]
    peak = _peak(crop)
    source = peak > threshold
    if mask is not None:
        source &= mask[v0:v1, u0:u1]
    excess = np.where(source, peak - threshold, 0.0)
    excess = excess.astype(np.float32)[..., None]
    if colors is None:
        scattered = crop * (excess / np.maximum(peak[..., None], 1e-12))
    else:
        if colors.ndim == 3:
            colors = colors[v0:v1, u0:u1]
        scattered = excess * (colors / np.maximum(colors.max(axis=-1, keepdims=True), 1e-12))
    halo = 0.7 * cv2.GaussianBlur(scattered, (0, 0), radius_px) + 0.3 * _wide_blur(scattered, 3.0 * radius_px)
    out = img if inplace else img.copy()
    out[v0:v1, u0:u1] += spill * excess + strength * halo
    return out


def _peak(img: np.ndarray) -> np.ndarray:
    """Brightest channel: elementwise maxima, several times faster than ``img.max(axis=2)``."""
    return np.maximum(np.maximum(img[..., 0], img[..., 1]), img[..., 2])


def _bounding_box(mask: np.ndarray) -> tuple[int, int, int, int] | None:
    """``(row0, row1, col0, col1)`` (ends exclusive) of the true pixels of ``mask``, or None."""
    rows = np.flatnonzero(mask.any(axis=1))
    if len(rows) == 0:
        return None
    cols = np.flatnonzero(mask.any(axis=0))
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


def _wide_blur(img: np.ndarray, sigma_px: float, factor: int = 4) -> np.ndarray:
    """Gaussian blur of a smooth, wide lobe at 1/``factor`` resolution (10x cheaper, same look)."""
    h, w, _ = img.shape
    if sigma_px < 2.0 * factor or h < 4 * factor or w < 4 * factor:
        return cv2.GaussianBlur(img, (0, 0), sigma_px)
    small = cv2.resize(img, (w // factor, h // factor), interpolation=cv2.INTER_AREA)
    small = cv2.GaussianBlur(small, (0, 0), sigma_px / factor)
    return cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)


def sun_in_view(
    sun_dir_cam: np.ndarray, intrinsics: CameraIntrinsics, falloff_rad: float = 0.35
) -> tuple[tuple[float, float] | None, float]:
    """Where the sun projects and how strongly it glares.

    Args:
        sun_dir_cam: direction to the sun in the camera optical frame (x right, y down, z fwd).
        intrinsics: the camera.
        falloff_rad: angle beyond the image corner over which glare fades [rad] (Gaussian).

    Returns:
        ``(sun_uv, strength)``: the sun's pixel position [px] (may lie outside the image) and a
        glare strength in [0, 1] -- 1 with the sun inside the image's half-diagonal field of view.
        ``(None, 0.0)`` when the sun is behind the camera or too far off axis to matter.
    """
    d = np.asarray(sun_dir_cam, dtype=np.float64).reshape(-1)
    if d.shape != (3,) or not np.linalg.norm(d) > 0:
        raise ConfigError(
            f"sun_dir_cam {sun_dir_cam!r} is not a non-zero 3-vector",
            "pass the sun direction in camera coordinates, e.g. from Camera.world_to_camera",
        )
    d = d / np.linalg.norm(d)
    if d[2] <= 1e-3:
        return None, 0.0
    k = intrinsics
    half_diag = math.atan(math.hypot(k.cx, k.cy) / k.fx)
    off_axis = math.acos(min(d[2], 1.0))
    strength = math.exp(-((max(off_axis - half_diag, 0.0) / falloff_rad) ** 2))
    if strength < 1e-3:
        return None, 0.0
    return (k.fx * d[0] / d[2] + k.cx, k.fy * d[1] / d[2] + k.cy), strength


#: Flare ghosts: position along the sun -> centre line (0 = image centre, -1 = the sun,
#: +1 = mirror of the sun), radius as a fraction of the image width, and tint.
_GHOSTS = (
    (-0.45, 0.030, (1.0, 0.8, 0.5)),
    (0.30, 0.020, (0.6, 0.9, 1.0)),
    (0.65, 0.055, (0.5, 1.0, 0.6)),
    (1.00, 0.015, (1.0, 0.6, 0.9)),
    (1.40, 0.090, (0.6, 0.7, 1.0)),
)
_SUN_RGB = np.array([1.0, 0.96, 0.88], dtype=np.float32)


def _add_disc(light: np.ndarray, cu: float, cv: float, radius: float, rgb: np.ndarray) -> None:
    """Add a soft disc (edge fading over the outer 30 %, like a defocused aperture) in place."""
    h, w, _ = light.shape
    u0, u1 = max(int(cu - radius), 0), min(int(cu + radius) + 1, w)
    v0, v1 = max(int(cv - radius), 0), min(int(cv + radius) + 1, h)
    if u0 >= u1 or v0 >= v1:
        return
    du = np.arange(u0, u1, dtype=np.float32) + 0.5 - cu  # pixel centres
    dv = np.arange(v0, v1, dtype=np.float32) + 0.5 - cv
    r = np.sqrt(dv[:, None] ** 2 + du[None, :] ** 2) / radius
    light[v0:v1, u0:u1] += np.clip((1.0 - r) / 0.3, 0.0, 1.0)[..., None] * rgb


def sun_glare(
    img: np.ndarray,
    sun_uv: tuple[float, float] | None,
    sun_in_view_strength: float,
    *,
    glare_strength: float = 0.4,
    flare_strength: float = 0.3,
    sun_radius_px: float = 10.0,
    sun_radiance: float = 50.0,
) -> np.ndarray:
    """Veiling glare, the sun disc and lens-flare ghosts, added in scene-linear light.

    The veil is a uniform lift plus a ``1 / (1 + (r / r0)^2)`` glow around the sun; the ghosts are
    soft tinted discs on the line through the sun and the image centre. Everything scales with
    ``sun_in_view_strength`` (see :func:`sun_in_view`). ``sun_uv=None`` returns ``img`` unchanged.
    """
    img = _check_image(img, "img")
    if sun_uv is None or sun_in_view_strength <= 0.0:
        return img
    h, w, _ = img.shape
    su, sv = float(sun_uv[0]), float(sun_uv[1])
    r0 = 0.08 * w
    du2 = ((np.arange(w, dtype=np.float32) + 0.5 - su) / r0) ** 2
    dv2 = ((np.arange(h, dtype=np.float32) + 0.5 - sv) / r0) ** 2
    veil = glare_strength * (0.1 + 0.9 / (1.0 + dv2[:, None] + du2[None, :]))
    light = veil[..., None] * _SUN_RGB
    _add_disc(light, su, sv, sun_radius_px, sun_radiance * _SUN_RGB)
    cu, cv = 0.5 * w, 0.5 * h
    for along, radius_frac, tint in _GHOSTS:
        rgb = 0.25 * flare_strength * np.asarray(tint, dtype=np.float32)
        _add_disc(light, cu + along * (cu - su), cv + along * (cv - sv), radius_frac * w, rgb)
    return img + np.float32(sun_in_view_strength) * light


def motion_blur(
    img: np.ndarray,
    speed_mps: float,
    exposure_s: float,
    *,
    depth_m: float = 20.0,
    focus_uv: tuple[float, float] | None = None,
    max_samples: int = 16,
) -> np.ndarray:
    """Zoom blur of forward ego motion during the exposure.

    The camera advances ``d = speed_mps * exposure_s`` [m]; a point at depth ``depth_m`` and
    image radius r from the focus of expansion moves outward by ``r * d / depth_m`` [px]. The
    frame is the average of the image zoomed by ``1 + s (k + 0.5) / n`` about the focus,
    ``s = d / depth_m``, with n samples (about one per pixel of the longest streak).

    Args:
        depth_m: one representative scene depth [m] (the render has no per-pixel blur depth).
        focus_uv: focus of expansion [px]; default the image centre (straight-ahead motion).
    """
    img = _check_image(img, "img")
    scale = max(speed_mps, 0.0) * exposure_s / depth_m
    h, w, _ = img.shape
    fu, fv = focus_uv if focus_uv is not None else (0.5 * w, 0.5 * h)
    corner_r = max(math.hypot(x - fu, y - fv) for x in (0, w) for y in (0, h))
    streak_px = scale * corner_r
    if streak_px < 0.1:  # below a tenth of a pixel nothing visible happens; keep it exact
        return img
    n = int(min(max(math.ceil(streak_px), 2), max_samples))
    acc = np.empty_like(img)
    sample = np.empty_like(img)
    for k in range(n):
        s = 1.0 + scale * (k + 0.5) / n
        # inverse map: dst(x) = src(f + (x - f) / s); the -0.5 moves to pixel-centre indexing
        m = np.array([[1 / s, 0, (fu - 0.5) * (1 - 1 / s)], [0, 1 / s, (fv - 0.5) * (1 - 1 / s)]])
        cv2.warpAffine(
            img,
            m,
            (w, h),
            dst=acc if k == 0 else sample,
            flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REPLICATE,
        )
        if k:
            acc += sample
    acc /= np.float32(n)
    return acc


def noise_seed(rng: np.random.Generator) -> int:
    """The one draw from ``rng`` that seeds a frame's sensor noise (see :func:`standard_normal`)."""
    return int(rng.integers(0, 2**31 - 1))


def standard_normal(seed: int, shape: tuple[int, ...]) -> np.ndarray:
    """A float32 field of standard normal samples from OpenCV's generator seeded with ``seed``.

    OpenCV's generator is several times faster than numpy's for a full frame and just as
    deterministic; its state is per thread, so the field can be drawn on a worker thread (the
    renderer draws it while pybullet renders the frame) and is the same on every thread.
    """
    cv2.setRNGSeed(int(seed))
    out = np.empty(shape, np.float32)
    cv2.randn(out, 0.0, 1.0)
    return out


def sensor_noise(
    img: np.ndarray,
    gain_db: float,
    rng: np.random.Generator,
    *,
    shot_noise_dn: float = 2.0,
    read_noise_dn: float = 0.5,
    normal: np.ndarray | None = None,
) -> np.ndarray:
    """Gaussian approximation of shot and read noise.

    ``var = (shot/255)^2 * G * signal + (read/255 * G)^2`` with ``G = 10**(gain_db/20)``:
    ``shot_noise_dn`` is the shot-noise std at full scale and unity gain, and both grow with gain
    because fewer electrons make the same output level.

    Args:
        normal: the frame's standard normal field, ``standard_normal(noise_seed(rng), img.shape)``
            drawn ahead; it is overwritten by the result. None draws it here, from ``rng``.
    """
    img = _check_image(img, "img")
    g = 10.0 ** (gain_db / 20.0)
    std = np.maximum(img, 0.0)
    std *= np.float32((shot_noise_dn / 255.0) ** 2 * g)
    std += np.float32((read_noise_dn / 255.0 * g) ** 2)
    np.sqrt(std, out=std)
    if normal is None:
        normal = standard_normal(noise_seed(rng), img.shape)
    elif normal.shape != img.shape or normal.dtype != np.float32:
        raise ConfigError(
            f"normal is {normal.dtype} {normal.shape}, expected float32 {img.shape}",
            "pass standard_normal(noise_seed(rng), img.shape), or None",
        )
    noise = normal
    noise *= std
    noise += img
    return noise


def tonemap(img: np.ndarray, gamma: float = 2.2, highlight_clip: float = 1.0) -> np.ndarray:
    """Linear light -> uint8: clip at ``highlight_clip`` (maps to 255), then ``x**(1/gamma)``."""
    img = _check_image(img, "img")
    # A 4096-entry lookup table instead of a per-pixel power: same curve to within 1 DN.
    lut = _tone_lut(float(gamma))
    idx = img * np.float32(4095.0 / highlight_clip)
    np.clip(idx, 0.0, 4095.0, out=idx)
    # np.take with a uint16 index is 3x faster than fancy indexing with an int16 one
    return np.take(lut, idx.astype(np.uint16))


_TONE_LUTS: dict[float, np.ndarray] = {}


def _tone_lut(gamma: float) -> np.ndarray:
    lut = _TONE_LUTS.get(gamma)
    if lut is None:
        lut = np.rint((np.arange(4096) / 4095.0) ** (1.0 / gamma) * 255.0).astype(np.uint8)
        _TONE_LUTS[gamma] = lut
    return lut


def jpeg(img_uint8: np.ndarray, quality: int = 90) -> np.ndarray:
    """JPEG encode/decode round trip of an RGB uint8 image (compression artefacts)."""
    if (
        not isinstance(img_uint8, np.ndarray)
        or img_uint8.dtype != np.uint8
        or img_uint8.ndim != 3
        or img_uint8.shape[2] != 3
    ):
        raise ConfigError(
            f"jpeg input is {getattr(img_uint8, 'dtype', type(img_uint8).__name__)} "
            f"{getattr(img_uint8, 'shape', '')}, expected uint8 (H, W, 3)",
            "tone-map to uint8 first (isp.tonemap)",
        )
    # OpenCV codecs expect BGR; converting keeps the chroma subsampling on the right channels
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(img_uint8, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise ConfigError(f"JPEG encoding failed at quality {quality}", "use a quality in 1..100")
    return cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)


# -- the pipeline ----------------------------------------------------------------------------


@dataclass(frozen=True)
class IspParams:
    """Camera pipeline settings.

    Attributes:
        gamma: display gamma of the tone curve.
        highlight_clip: linear value mapped to 255 (the white point).
        bloom_strength: halo gain (0 turns bloom off).
        bloom_threshold: linear level above which pixels bloom (sensor saturation).
        bloom_radius_px: inner halo sigma [px].
        bloom_spill: fraction of the light above saturation that whitens the core.
        glare_strength: veiling glare level at the sun (linear light).
        flare_strength: lens-flare ghost level (linear light).
        shot_noise_dn: shot-noise std at full scale, unity gain [DN].
        read_noise_dn: read-noise std at unity gain [DN].
        blur_sigma_px: optical blur sigma [px] (0 = off).
        motion_blur_depth_m: representative depth for the zoom blur [m].
        jpeg_quality: 1..100, or None for no compression.
    """

    gamma: float = 2.2
    highlight_clip: float = 1.0
    bloom_strength: float = 0.3
    bloom_threshold: float = 1.0
    bloom_radius_px: float = 4.0
    bloom_spill: float = 0.3
    glare_strength: float = 0.4
    flare_strength: float = 0.3
    shot_noise_dn: float = 2.0
    read_noise_dn: float = 0.5
    blur_sigma_px: float = 0.5
    motion_blur_depth_m: float = 20.0
    jpeg_quality: int | None = 90

    def __post_init__(self) -> None:
        positive = ("gamma", "highlight_clip", "bloom_threshold", "bloom_radius_px", "motion_blur_depth_m")
        non_negative = (
            "bloom_strength",
            "bloom_spill",
            "glare_strength",
            "flare_strength",
            "shot_noise_dn",
            "read_noise_dn",
            "blur_sigma_px",
        )
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(
                    f"IspParams.{name}={getattr(self, name)} must be > 0", f"set {name} to a positive value"
                )
        for name in non_negative:
            if not getattr(self, name) >= 0:
                raise ConfigError(f"IspParams.{name}={getattr(self, name)} must be >= 0", f"set {name} to zero or more")
        if self.jpeg_quality is not None and not 1 <= self.jpeg_quality <= 100:
            raise ConfigError(
                f"IspParams.jpeg_quality={self.jpeg_quality} is outside 1..100",
                "use 1..100, or None to skip compression",
            )


class Isp:
    """The camera pipeline: linear float render in, uint8 RGB frame out.

    Args:
        params: pipeline settings.
    """

    def __init__(self, params: IspParams | None = None) -> None:
        self.params = params if params is not None else IspParams()

    def __repr__(self) -> str:
        return f"Isp({self.params!r})"

    def process(
        self,
        linear_rgb: np.ndarray,
        *,
        rng: np.random.Generator,
        lamp_mask: np.ndarray | None = None,
        lamp_colors: np.ndarray | None = None,
        ev: float = 0.0,
        gain_db: float = 0.0,
        exposure_s: float = 2e-3,
        ego_speed_mps: float = 0.0,
        sun_uv: tuple[float, float] | None = None,
        sun_strength: float = 0.0,
        normal: np.ndarray | None = None,
    ) -> np.ndarray:
        """Run one frame through the pipeline (order in the module docstring).

        Args:
            linear_rgb: float (H, W, 3) linear light, 1.0 = full scale at nominal exposure.
            rng: the only source of randomness (sensor noise).
            lamp_mask: (H, W) bool of lit lamp pixels (restricts bloom to lamps); None = any.
            lamp_colors: halo hue, (3,) or (H, W, 3); None = from the image.
            ev, gain_db: exposure [EV] and analog gain [dB], e.g. from :class:`~tlsim.render.exposure.ExposureSample`.
            exposure_s: exposure time [s] (motion-blur length).
            ego_speed_mps: forward ego speed [m/s].
            sun_uv, sun_strength: from :func:`sun_in_view`; None / 0 = no sun.
            normal: the frame's noise field drawn ahead (see :func:`sensor_noise`); None = draw it here.

        Returns:
            uint8 (H, W, 3) RGB frame.
        """
        p = self.params
        img = _check_image(linear_rgb)
        if lamp_mask is not None:
            _check_mask(lamp_mask, img.shape[:2])
        img = sun_glare(img, sun_uv, sun_strength, glare_strength=p.glare_strength, flare_strength=p.flare_strength)
        img = apply_exposure(img, ev, gain_db)
        if p.bloom_strength > 0:
            img = bloom(
                img,
                lamp_mask,
                lamp_colors,
                threshold=p.bloom_threshold,
                strength=p.bloom_strength,
                radius_px=p.bloom_radius_px,
                spill=p.bloom_spill,
                inplace=True,  # ``img`` is apply_exposure's new array
            )
        if p.blur_sigma_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), p.blur_sigma_px)
        img = motion_blur(img, ego_speed_mps, exposure_s, depth_m=p.motion_blur_depth_m)
        img = sensor_noise(
            img, gain_db, rng, shot_noise_dn=p.shot_noise_dn, read_noise_dn=p.read_noise_dn, normal=normal
        )
        out = tonemap(img, p.gamma, p.highlight_clip)
        return out if p.jpeg_quality is None else jpeg(out, p.jpeg_quality)
