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

LED flicker
-----------
A PWM-driven LED at ``f`` Hz with duty cycle ``D`` is on during ``[k/f, (k + D)/f)``. An exposure
``[t0, t0 + t_e]`` integrates the on-time inside it. With the cumulative on-time in periods
``F(x) = floor(x) D + min(x - floor(x), D)`` and ``x0 = t0 f``, the on-fraction of the frame is::

    on_fraction = (F(x0 + t_e f) - F(x0)) / (t_e f)        (its mean over phase is D)

The frame misses every on interval exactly when the window lies inside one off interval, i.e.
``x0 mod 1`` in ``[D, 1 - t_e f]``. For a uniformly random phase the dark-frame rate is therefore::

    P(dark) = max(0, 1 - D - t_e f)

so with ``t_e >= 1/f`` (or ``t_e >= (1 - D)/f``) the lamp always images lit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from tlsim.errors import ConfigError
from tlsim.render.camera import CameraIntrinsics

EXPOSURE_MODES = ("constant", "random_walk", "ramp")

#: One stop in dB of gain: 20 log10(2).
_DB_PER_STOP = 20.0 * math.log10(2.0)


# -- exposure schedule -----------------------------------------------------------------------


@dataclass(frozen=True)
class ExposureSample:
    """The exposure of one frame.

    Attributes:
        t_s: frame time [s].
        ev_target: brightness the auto-exposure wants, in stops relative to nominal [EV].
        ev: the part realised by exposure time, ``log2(exposure_s / base_exposure_s)`` [EV].
        gain_db: analog gain [dB]; realises what exposure time could not (night, tunnels).
        exposure_s: exposure time [s].
    """

    t_s: float
    ev_target: float
    ev: float
    gain_db: float
    exposure_s: float


@dataclass(frozen=True)
class ExposureSchedule:
    """How the camera's exposure varies over an episode.

    Modes:
        ``constant``: ``ev_mean`` throughout.
        ``random_walk``: Ornstein-Uhlenbeck around ``ev_mean`` with stationary std ``ev_std``
            [EV] and time constant ``tau_s`` [s] (auto-exposure hunting, clouds).
        ``ramp``: linear from ``ev_start`` to ``ev_end`` over ``ramp_duration_s`` [s] beginning at
            ``ramp_start_s`` [s] (tunnel exit, turning into the sun).

    The target EV is split the way an auto-exposure does: exposure time
    ``base_exposure_s * 2**ev_target`` clipped to ``[min_exposure_s, max_exposure_s]``, and the
    rest, when exposure time is at its maximum, as gain on top of ``gain_db`` (up to
    ``max_gain_db``). The image brightness factor is ``2**ev * 10**(gain_db / 20)``.
    """

    mode: str = "constant"
    ev_mean: float = 0.0
    ev_std: float = 0.5
    tau_s: float = 2.0
    ev_start: float = 0.0
    ev_end: float = 0.0
    ramp_start_s: float = 0.0
    ramp_duration_s: float = 1.0
    base_exposure_s: float = 2e-3
    min_exposure_s: float = 1.0 / 8000.0
    max_exposure_s: float = 1.0 / 30.0
    gain_db: float = 0.0
    max_gain_db: float = 36.0

    def __post_init__(self) -> None:
        if self.mode not in EXPOSURE_MODES:
            raise ConfigError(
                f"exposure mode {self.mode!r} is unknown",
                f"use one of {', '.join(EXPOSURE_MODES)}",
            )
        if self.ev_std < 0 or self.tau_s <= 0 or self.ramp_duration_s <= 0:
            raise ConfigError(
                f"exposure schedule needs ev_std >= 0, tau_s > 0, ramp_duration_s > 0 "
                f"(got {self.ev_std}, {self.tau_s}, {self.ramp_duration_s})",
                "fix those values in the exposure config",
            )
        if not 0 < self.min_exposure_s <= self.base_exposure_s <= self.max_exposure_s:
            raise ConfigError(
                f"exposure times need 0 < min_exposure_s <= base_exposure_s <= max_exposure_s "
                f"(got {self.min_exposure_s}, {self.base_exposure_s}, {self.max_exposure_s})",
                "fix the exposure times [s] in the exposure config",
            )
        if not 0 <= self.gain_db <= self.max_gain_db:
            raise ConfigError(
                f"exposure gains need 0 <= gain_db <= max_gain_db "
                f"(got {self.gain_db}, {self.max_gain_db})",
                "fix the gains [dB] in the exposure config",
            )

    def ev_at(self, t_s: float) -> float:
        """Deterministic target EV at time ``t_s`` [s] (the mean for ``random_walk``)."""
        if self.mode == "ramp":
            frac = min(max((t_s - self.ramp_start_s) / self.ramp_duration_s, 0.0), 1.0)
            return self.ev_start + frac * (self.ev_end - self.ev_start)
        return self.ev_mean

    def start(self, rng: np.random.Generator, t_s: float = 0.0) -> ExposureSample:
        """First frame; ``random_walk`` draws from its stationary distribution."""
        ev = self.ev_at(t_s)
        if self.mode == "random_walk":
            ev += self.ev_std * float(rng.standard_normal())
        return self._realise(t_s, ev)

    def step(self, prev: ExposureSample, dt_s: float, rng: np.random.Generator) -> ExposureSample:
        """The frame ``dt_s`` [s] after ``prev``.

        ``random_walk`` uses the exact OU transition, so the statistics do not depend on the
        frame rate: ``x' = mu + (x - mu) a + std sqrt(1 - a^2) n``, ``a = exp(-dt / tau)``.
        """
        if dt_s < 0:
            raise ConfigError(f"exposure step dt_s={dt_s} is negative", "step forward in time")
        t_s = prev.t_s + dt_s
        if self.mode != "random_walk":
            return self._realise(t_s, self.ev_at(t_s))
        a = math.exp(-dt_s / self.tau_s)
        noise = self.ev_std * math.sqrt(1.0 - a * a) * float(rng.standard_normal())
        return self._realise(t_s, self.ev_mean + (prev.ev_target - self.ev_mean) * a + noise)

    def _realise(self, t_s: float, ev_target: float) -> ExposureSample:
        exposure_s = min(
            max(self.base_exposure_s * 2.0**ev_target, self.min_exposure_s), self.max_exposure_s
        )
        ev = math.log2(exposure_s / self.base_exposure_s)
        gain_db = min(self.gain_db + max(ev_target - ev, 0.0) * _DB_PER_STOP, self.max_gain_db)
        return ExposureSample(t_s, ev_target, ev, gain_db, exposure_s)


# -- LED flicker -----------------------------------------------------------------------------


def _check_led(exposure_s: float, pwm_hz: float, duty: float) -> None:
    if not (np.all(np.asarray(exposure_s) > 0) and pwm_hz > 0 and 0 < duty <= 1):
        raise ConfigError(
            f"LED flicker needs exposure_s > 0, pwm_hz > 0, 0 < duty <= 1 "
            f"(got {exposure_s}, {pwm_hz}, {duty})",
            "pass an exposure time [s], a PWM frequency [Hz] and a duty cycle in (0, 1]",
        )


def _on_periods(x: np.ndarray, duty: float) -> np.ndarray:
    """Cumulative on-time from 0 to ``x`` periods, in periods."""
    whole = np.floor(x)
    return whole * duty + np.minimum(x - whole, duty)


def led_on_fraction(exposure_s, phase, pwm_hz: float = 90.0, duty: float = 0.5) -> np.ndarray:
    """Exact fraction of the exposure window during which the LED is on, in [0, 1].

    Args:
        exposure_s: exposure time(s) [s].
        phase: window start as a fraction of the PWM period after an on-edge (any real; mod 1).
        pwm_hz: PWM frequency [Hz].
        duty: on fraction of each period.

    A renderer whose lamp radiance is the time-averaged (perceived) one should draw the lamp at
    ``radiance * on_fraction / duty`` in that frame.
    """
    _check_led(exposure_s, pwm_hz, duty)
    x0 = np.asarray(phase, dtype=np.float64)
    width = np.asarray(exposure_s, dtype=np.float64) * pwm_hz
    return (_on_periods(x0 + width, duty) - _on_periods(x0, duty)) / width


def led_lit_in_frame(exposure_s, phase, pwm_hz: float = 90.0, duty: float = 0.5) -> np.ndarray:
    """Whether the exposure window overlaps any on interval (bool, same shape as ``phase``)."""
    return led_on_fraction(exposure_s, phase, pwm_hz, duty) > 0.0


def led_dark_frame_probability(exposure_s, pwm_hz: float = 90.0, duty: float = 0.5):
    """Chance that a lit LED images dark, for a uniformly random phase:
    ``max(0, 1 - duty - exposure_s * pwm_hz)``."""
    _check_led(exposure_s, pwm_hz, duty)
    return np.maximum(0.0, 1.0 - duty - np.asarray(exposure_s, dtype=np.float64) * pwm_hz)


def led_visible_fraction(exposure_s, pwm_hz: float = 90.0, duty: float = 0.5):
    """Fraction of frames in which a lit LED images lit: ``1 - led_dark_frame_probability``."""
    return 1.0 - led_dark_frame_probability(exposure_s, pwm_hz, duty)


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
    """
    img = _check_image(img, "img")
    h, w, _ = img.shape
    # elementwise maxima: several times faster than img.max(axis=2) over a length-3 axis
    peak = np.maximum(np.maximum(img[..., 0], img[..., 1]), img[..., 2])
    source = peak > threshold
    if lamp_mask is not None:
        source &= _check_mask(lamp_mask, (h, w))
    colors = None if lamp_colors is None else np.asarray(lamp_colors, dtype=np.float32)
    if colors is not None and colors.shape not in ((3,), (h, w, 3)):
        raise ConfigError(
            f"lamp_colors has shape {colors.shape}, expected (3,) or ({h}, {w}, 3)",
            "pass one RGB colour or one per pixel",
        )
    rows, cols = np.nonzero(source.any(axis=1))[0], np.nonzero(source.any(axis=0))[0]
    if len(rows) == 0:
        return img
    # work in the lamps' bounding box grown by 3 sigma of the wide lobe: lamps are a few
    # hundred pixels of a frame, and the halo is ~0 beyond that
    pad = int(math.ceil(9.0 * radius_px))
    v0, v1 = max(rows[0] - pad, 0), min(rows[-1] + pad + 1, h)
    u0, u1 = max(cols[0] - pad, 0), min(cols[-1] + pad + 1, w)
    crop = img[v0:v1, u0:u1]
    excess = np.where(source[v0:v1, u0:u1], peak[v0:v1, u0:u1] - threshold, 0.0)
    excess = excess.astype(np.float32)[..., None]
    if colors is None:
        scattered = crop * (excess / np.maximum(peak[v0:v1, u0:u1, None], 1e-12))
    else:
        if colors.ndim == 3:
            colors = colors[v0:v1, u0:u1]
        scattered = excess * (colors / np.maximum(colors.max(axis=-1, keepdims=True), 1e-12))
    halo = 0.7 * cv2.GaussianBlur(scattered, (0, 0), radius_px) + 0.3 * _wide_blur(
        scattered, 3.0 * radius_px
    )
    out = img.copy()
    out[v0:v1, u0:u1] += spill * excess + strength * halo
    return out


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
    strength = math.exp(-(max(off_axis - half_diag, 0.0) / falloff_rad) ** 2)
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
    acc = np.zeros_like(img)
    for k in range(n):
        s = 1.0 + scale * (k + 0.5) / n
        # inverse map: dst(x) = src(f + (x - f) / s); the -0.5 moves to pixel-centre indexing
        m = np.array([[1 / s, 0, (fu - 0.5) * (1 - 1 / s)], [0, 1 / s, (fv - 0.5) * (1 - 1 / s)]])
        acc += cv2.warpAffine(
            img, m, (w, h), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REPLICATE,
        )
    return acc / n


def sensor_noise(
    img: np.ndarray,
    gain_db: float,
    rng: np.random.Generator,
    *,
    shot_noise_dn: float = 2.0,
    read_noise_dn: float = 0.5,
) -> np.ndarray:
    """Gaussian approximation of shot and read noise.

    ``var = (shot/255)^2 * G * signal + (read/255 * G)^2`` with ``G = 10**(gain_db/20)``:
    ``shot_noise_dn`` is the shot-noise std at full scale and unity gain, and both grow with gain
    because fewer electrons make the same output level.
    """
    img = _check_image(img, "img")
    g = 10.0 ** (gain_db / 20.0)
    std = np.maximum(img, 0.0)
    std *= np.float32((shot_noise_dn / 255.0) ** 2 * g)
    std += np.float32((read_noise_dn / 255.0 * g) ** 2)
    np.sqrt(std, out=std)
    # OpenCV's generator, seeded from ``rng``, is several times faster than numpy's for a
    # full frame and just as deterministic.
    cv2.setRNGSeed(int(rng.integers(0, 2**31 - 1)))
    noise = np.empty(img.shape, np.float32)
    cv2.randn(noise, 0.0, 1.0)
    noise *= std
    noise += img
    return noise


def tonemap(img: np.ndarray, gamma: float = 2.2, highlight_clip: float = 1.0) -> np.ndarray:
    """Linear light -> uint8: clip at ``highlight_clip`` (maps to 255), then ``x**(1/gamma)``."""
    img = _check_image(img, "img")
    # A 4096-entry lookup table instead of a per-pixel power: same curve to within 1 DN.
    lut = _tone_lut(float(gamma))
    idx = np.clip(img * np.float32(4095.0 / highlight_clip), 0.0, 4095.0).astype(np.int16)
    return lut[idx]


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
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(img_uint8, cv2.COLOR_RGB2BGR),
                           [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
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
        positive = ("gamma", "highlight_clip", "bloom_threshold", "bloom_radius_px",
                    "motion_blur_depth_m")
        non_negative = ("bloom_strength", "bloom_spill", "glare_strength", "flare_strength",
                        "shot_noise_dn", "read_noise_dn", "blur_sigma_px")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ConfigError(f"IspParams.{name}={getattr(self, name)} must be > 0",
                                  f"set {name} to a positive value")
        for name in non_negative:
            if not getattr(self, name) >= 0:
                raise ConfigError(f"IspParams.{name}={getattr(self, name)} must be >= 0",
                                  f"set {name} to zero or more")
        if self.jpeg_quality is not None and not 1 <= self.jpeg_quality <= 100:
            raise ConfigError(f"IspParams.jpeg_quality={self.jpeg_quality} is outside 1..100",
                              "use 1..100, or None to skip compression")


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
    ) -> np.ndarray:
        """Run one frame through the pipeline (order in the module docstring).

        Args:
            linear_rgb: float (H, W, 3) linear light, 1.0 = full scale at nominal exposure.
            rng: the only source of randomness (sensor noise).
            lamp_mask: (H, W) bool of lit lamp pixels (restricts bloom to lamps); None = any.
            lamp_colors: halo hue, (3,) or (H, W, 3); None = from the image.
            ev, gain_db: exposure [EV] and analog gain [dB], e.g. from :class:`ExposureSample`.
            exposure_s: exposure time [s] (motion-blur length).
            ego_speed_mps: forward ego speed [m/s].
            sun_uv, sun_strength: from :func:`sun_in_view`; None / 0 = no sun.

        Returns:
            uint8 (H, W, 3) RGB frame.
        """
        p = self.params
        img = _check_image(linear_rgb)
        if lamp_mask is not None:
            _check_mask(lamp_mask, img.shape[:2])
        img = sun_glare(img, sun_uv, sun_strength, glare_strength=p.glare_strength,
                        flare_strength=p.flare_strength)
        img = apply_exposure(img, ev, gain_db)
        if p.bloom_strength > 0:
            img = bloom(img, lamp_mask, lamp_colors, threshold=p.bloom_threshold,
                        strength=p.bloom_strength, radius_px=p.bloom_radius_px,
                        spill=p.bloom_spill)
        if p.blur_sigma_px > 0:
            img = cv2.GaussianBlur(img, (0, 0), p.blur_sigma_px)
        img = motion_blur(img, ego_speed_mps, exposure_s, depth_m=p.motion_blur_depth_m)
        img = sensor_noise(img, gain_db, rng, shot_noise_dn=p.shot_noise_dn,
                           read_noise_dn=p.read_noise_dn)
        out = tonemap(img, p.gamma, p.highlight_clip)
        return out if p.jpeg_quality is None else jpeg(out, p.jpeg_quality)
