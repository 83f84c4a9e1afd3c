"""The ego's camera rig: named cameras on one mount, and the two the project ships.

A rig is an ordered set of :class:`RigCamera` (a name and a :class:`~tlsim.render.camera.Camera`).
The one camera model stays :mod:`tlsim.render.camera`: the ground truth of every stream and the
selector's projections both use the rig's :class:`Camera` objects.

The shipped cameras, on the same mount (1.4 m up, 1.5 m ahead of the reference point):

* ``wide``: 640x384, 40 deg horizontal FOV (focal length 879 px), today's single camera.
* ``tele``: 640x384, 16 deg (2277 px). The FOV is chosen so that a 0.35 m head at 150 m is at
  least 5 px wide: ``0.35 * f / 150 >= 5`` needs ``f >= 2143 px``, i.e. a FOV of at most 17.0 deg;
  16 deg gives 5.3 px there (the wide camera gives 2.1 px).

``--cameras wide`` keeps the single wide camera; ``--cameras rig`` (or ``wide,tele``) is both.
A scene or a case may list its own cameras (:func:`parse_cameras`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Sequence

from tlsim.errors import ConfigError
from tlsim.render.camera import Camera, CameraIntrinsics, CameraMount

WIDE_HFOV_DEG = 40.0
TELE_HFOV_DEG = 16.0
#: Names ``--cameras`` accepts besides a comma-separated list of camera names.
PRESETS = ("wide", "rig")


@dataclass(frozen=True)
class RigCamera:
    """One camera of the rig.

    Attributes:
        name: its name in labels, reports and options (``wide``, ``tele``...).
        camera: its intrinsics and mount.
    """

    name: str
    camera: Camera

    @property
    def focal_px(self) -> float:
        """Horizontal focal length [px]: the selection ranks cameras by it."""
        return self.camera.intrinsics.fx


def wide_camera() -> RigCamera:
    return RigCamera("wide", Camera(CameraIntrinsics.from_fov(640, 384, hfov_deg=WIDE_HFOV_DEG)))


def tele_camera() -> RigCamera:
    return RigCamera("tele", Camera(CameraIntrinsics.from_fov(640, 384, hfov_deg=TELE_HFOV_DEG)))


#: The cameras a name in ``--cameras`` stands for.
SHIPPED = {"wide": wide_camera, "tele": tele_camera}


@dataclass(frozen=True)
class Rig:
    """An ordered set of cameras with distinct names (the first is the rig's reference camera).

    The reference camera is the one a single-camera consumer (a recognizer file, the env's
    ``camera`` observation) sees, and the selection's fallback is the widest camera.
    """

    cameras: tuple[RigCamera, ...]

    def __post_init__(self) -> None:
        if not self.cameras:
            raise ConfigError("the camera rig is empty", "list at least one camera, e.g. --cameras wide")
        names = [c.name for c in self.cameras]
        if len(set(names)) != len(names):
            raise ConfigError(f"camera names repeat in {names}", "give each camera of the rig its own name")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(c.name for c in self.cameras)

    def __len__(self) -> int:
        return len(self.cameras)

    def __getitem__(self, name: str) -> RigCamera:
        for c in self.cameras:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def widest(self) -> RigCamera:
        """The camera with the shortest focal length (the first of equals): the selection's fallback."""
        return min(self.cameras, key=lambda c: c.focal_px)

    def by_focal_length(self) -> list[RigCamera]:
        """The cameras, longest focal length first (ties keep the rig's order)."""
        return sorted(self.cameras, key=lambda c: -c.focal_px)


def default_rig() -> Rig:
    """The shipped rig: the wide camera and the telephoto on the same mount."""
    return Rig((wide_camera(), tele_camera()))


def wide_rig() -> Rig:
    return Rig((wide_camera(),))


def parse_cameras(value: Any, where: str = "--cameras") -> Rig:
    """A rig from an option or a YAML value.

    Args:
        value: ``None`` or ``"wide"`` (the single wide camera), ``"rig"`` (:func:`default_rig`), a
            comma-separated string or list of shipped names (``"wide,tele"``), or a list whose
            items are names or mappings ``{name, width_px, height_px, hfov_deg, mount: {height_m,
            forward_m, lateral_m, pitch_deg, yaw_deg, roll_deg}}``.
        where: what the value came from, for the error message.

    Raises:
        ConfigError: an unknown name, a malformed camera, or repeated names.
    """
    if value is None or value == "wide":
        return wide_rig()
    if value == "rig":
        return default_rig()
    items: Sequence[Any] = value.split(",") if isinstance(value, str) else value
    if not isinstance(items, (list, tuple)):
        raise ConfigError(f"{where}: expected a camera list, got {value!r}", _FIX)
    return Rig(tuple(_one_camera(item, where) for item in items))


_FIX = "use wide, rig, a list of wide/tele, or cameras given as {name, width_px, height_px, hfov_deg, mount}"
_MOUNT_KEYS = {"height_m", "forward_m", "lateral_m", "pitch_deg", "yaw_deg", "roll_deg"}


def _one_camera(item: Any, where: str) -> RigCamera:
    if isinstance(item, str):
        name = item.strip()
        if name not in SHIPPED:
            raise ConfigError(f"{where}: unknown camera '{name}'", _FIX)
        return SHIPPED[name]()
    if not isinstance(item, dict) or not isinstance(item.get("name"), str):
        raise ConfigError(f"{where}: a camera must be a name or a mapping with a name, got {item!r}", _FIX)
    unknown = set(item) - {"name", "width_px", "height_px", "hfov_deg", "mount"}
    if unknown:
        raise ConfigError(f"{where}: camera '{item['name']}' has unknown keys {sorted(unknown)}", _FIX)
    try:
        width, height = int(item.get("width_px", 640)), int(item.get("height_px", 384))
        hfov = float(item.get("hfov_deg", WIDE_HFOV_DEG))
        mount = _mount(item.get("mount") or {}, item["name"], where)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{where}: camera '{item['name']}' is malformed ({err})", _FIX) from None
    if not (0.0 < hfov < 180.0) or not math.isfinite(hfov):
        raise ConfigError(f"{where}: camera '{item['name']}' has hfov_deg {hfov}, outside (0, 180)", _FIX)
    return RigCamera(item["name"], Camera(CameraIntrinsics.from_fov(width, height, hfov_deg=hfov), mount))


def _mount(spec: Any, name: str, where: str) -> CameraMount:
    if not isinstance(spec, dict) or set(spec) - _MOUNT_KEYS:
        raise ConfigError(
            f"{where}: camera '{name}' has a malformed mount {spec!r}", f"use the keys {sorted(_MOUNT_KEYS)}"
        )
    base = {f.name: getattr(CameraMount(), f.name) for f in fields(CameraMount)}
    for key, val in spec.items():
        val = float(val)
        if not math.isfinite(val):
            raise ValueError(f"{key} is {val}")
        if key.endswith("_deg"):
            base[key[: -len("_deg")] + "_rad"] = math.radians(val)
        else:
            base[key] = val
    return CameraMount(**base)
