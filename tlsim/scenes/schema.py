"""The ``scene.yaml`` schema: frozen dataclasses, loaded strictly.

A scene folder holds ``scene.yaml`` plus SUMO plain XML and the built network.
Distances are metres, times seconds, speeds m/s, angles degrees where the key
says ``_deg`` and radians where it says ``_rad``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Literal, Optional

from tlsim.errors import ConfigError
from tlsim.render.rig import parse_cameras


@dataclass(frozen=True)
class PlainXml:
    """SUMO plain-XML sources that ``netconvert`` builds the network from (paths relative to the scene)."""

    nodes: str
    edges: str
    connections: Optional[str] = None
    tllogic: Optional[str] = None


@dataclass(frozen=True)
class NetworkSpec:
    """Where the scene's road network comes from.

    Attributes:
        net: the built ``.net.xml`` (committed; rebuilt by ``python -m tlsim.scenes build``).
        plain: plain XML sources, or ``None`` for a network used as given.
        netconvert_options: extra ``netconvert`` arguments used when building.
        additional: SUMO additional files (e.g. alternative signal programs) loaded with the net.
    """

    net: str
    plain: Optional[PlainXml] = None
    netconvert_options: tuple[str, ...] = ()
    additional: tuple[str, ...] = ()


@dataclass(frozen=True)
class RandomTraffic:
    """Random demand generated with SUMO's ``randomTrips.py`` when a scene has no routes.

    Attributes:
        period_s: mean time between departures [s] (smaller = denser traffic).
        end_s: last departure time [s].
        fringe_factor: how strongly trips start/end at the network's fringe.
        min_distance_m: shortest trip [m].
    """

    period_s: float = 2.0
    end_s: float = 3600.0
    fringe_factor: float = 5.0
    min_distance_m: float = 100.0

    def __post_init__(self) -> None:
        if self.period_s <= 0:
            raise ValueError("period_s must be > 0")


@dataclass(frozen=True)
class TrafficSpec:
    """Background traffic.

    Attributes:
        routes: SUMO route files; empty means random traffic is generated.
        random: parameters for generated traffic.
        scale: demand multiplier passed to SUMO ``--scale``.
    """

    routes: tuple[str, ...] = ()
    random: RandomTraffic = field(default_factory=RandomTraffic)
    scale: float = 1.0


@dataclass(frozen=True)
class EgoDims:
    """Ego vehicle size [m]."""

    length_m: float = 4.6
    width_m: float = 1.85
    height_m: float = 1.5


@dataclass(frozen=True)
class EgoRoute:
    """The ego's route.

    Attributes:
        start_lane: SUMO lane id the ego departs on (e.g. ``S_in_1``).
        end_edge: SUMO edge id the route ends on; the route between is SUMO's shortest path.
        via_edges: optional edges the route must pass, in order.
        depart_s: simulation time of departure [s].
        depart_pos_m: distance from the start lane's beginning [m].
        depart_speed_mps: initial speed [m/s].
    """

    start_lane: str
    end_edge: str
    via_edges: tuple[str, ...] = ()
    depart_s: float = 0.0
    depart_pos_m: float = 5.0
    depart_speed_mps: float = 13.89
    dims: EgoDims = field(default_factory=EgoDims)

    def __post_init__(self) -> None:
        if self.depart_s < 0 or self.depart_pos_m < 0 or self.depart_speed_mps < 0:
            raise ValueError("depart_s, depart_pos_m and depart_speed_mps must be >= 0")


Placement = Literal["far_side_pole", "near_side_pole", "mast_arm"]


@dataclass(frozen=True)
class HeadPlacement:
    """One signal head per signal group of an approach, placed by convention.

    Attributes:
        placement: ``far_side_pole`` (beyond the junction, at the road edge),
            ``near_side_pole`` (beside the stop line) or ``mast_arm`` (over the lanes it serves, far side).
        height_m: height of the head's centre above the road [m]; ``None`` uses the placement's default
            (3.0 m on a pole, 6.0 m on a mast arm).
    """

    placement: Placement = "far_side_pole"
    height_m: Optional[float] = None

    def __post_init__(self) -> None:
        if self.height_m is not None and not 1.0 <= self.height_m <= 12.0:
            raise ValueError(f"height_m {self.height_m} is outside 1..12 m")


@dataclass(frozen=True)
class ApproachHeads:
    """Head placements for one approach (an incoming edge of a signalized junction)."""

    edge: str
    heads: tuple[HeadPlacement, ...]


@dataclass(frozen=True)
class SignalsSpec:
    """Signal head placement: a default for every approach, overridden per approach edge."""

    default: tuple[HeadPlacement, ...] = (HeadPlacement("far_side_pole"),)
    approaches: tuple[ApproachHeads, ...] = ()


OccluderKind = Literal["tree", "sign", "parked_truck"]


@dataclass(frozen=True)
class Occluder:
    """A static occluder placed along a lane.

    Attributes:
        kind: ``tree`` (trunk + canopy), ``sign`` (board on a post) or ``parked_truck``.
        lane: SUMO lane id it stands beside.
        pos_m: distance along the lane from its start [m].
        lateral_m: offset from the lane centre, positive to the left [m] (a kerbside tree on the
            right of a 3.2 m lane is about -3.0).
        height_m, width_m, length_m: size [m]; ``None`` uses the kind's default.
    """

    kind: OccluderKind
    lane: str
    pos_m: float
    lateral_m: float = -3.0
    height_m: Optional[float] = None
    width_m: Optional[float] = None
    length_m: Optional[float] = None


@dataclass(frozen=True)
class ExposureSpec:
    """Per-frame exposure schedule.

    Attributes:
        mode: ``constant``, ``random_walk`` (EV wanders around ``ev_mean``) or ``ramp``
            (EV moves linearly from ``ev_mean`` to ``ev_end`` over ``ramp_s``).
        ev_mean: exposure value offset from the auto-exposure target [EV stops].
        ev_std: spread of the random walk [EV].
        tau_s: time constant of the random walk [s].
        ev_end, ramp_s: ramp end value [EV] and duration [s].
        gain_db: analog gain [dB]; more gain, more noise.
    """

    mode: Literal["constant", "random_walk", "ramp"] = "random_walk"
    ev_mean: float = 0.0
    ev_std: float = 0.5
    tau_s: float = 3.0
    ev_end: float = 0.0
    ramp_s: float = 10.0
    gain_db: float = 0.0


@dataclass(frozen=True)
class SunSpec:
    """Sun direction [deg]; azimuth clockwise from north, ``None`` derives it from the time of day."""

    azimuth_deg: Optional[float] = None
    elevation_deg: Optional[float] = None


@dataclass(frozen=True)
class FlickerSpec:
    """LED flicker: lamps are PWM-driven at ``pwm_hz`` with duty cycle ``duty`` (0..1)."""

    enabled: bool = True
    pwm_hz: float = 90.0
    duty: float = 0.5

    def __post_init__(self) -> None:
        if not 0.0 < self.duty <= 1.0 or self.pwm_hz <= 0:
            raise ValueError("flicker needs 0 < duty <= 1 and pwm_hz > 0")


@dataclass(frozen=True)
class LocalizationNoise:
    """Localization error model: slowly drifting bias plus white noise, seeded.

    Attributes:
        long_std_m, lat_std_m: white-noise std of longitudinal / lateral position [m].
        yaw_std_rad, pitch_std_rad: white-noise std of yaw / pitch [rad].
        bias_long_m, bias_lat_m, bias_yaw_rad, bias_pitch_rad: std of the drifting bias.
        bias_tau_s: correlation time of the bias [s].
        offset_long_m, offset_lat_m, offset_yaw_rad: a fixed error added to every estimate [m, m, rad]
            (a calibration or map-alignment error). It is not part of the selector's believed
            uncertainty, so it tests how the selector copes with an error it does not model.
    """

    long_std_m: float = 0.2
    lat_std_m: float = 0.1
    yaw_std_rad: float = 0.002
    pitch_std_rad: float = 0.002
    bias_long_m: float = 0.3
    bias_lat_m: float = 0.15
    bias_yaw_rad: float = 0.003
    bias_pitch_rad: float = 0.003
    bias_tau_s: float = 10.0
    offset_long_m: float = 0.0
    offset_lat_m: float = 0.0
    offset_yaw_rad: float = 0.0


@dataclass(frozen=True)
class Conditions:
    """Sensing conditions for rendering and localization.

    Attributes:
        time_of_day_h: local solar time [h], 0..24; night is roughly before 6 and after 19.
        exposure, sun, led_flicker, localization_noise: see their classes.
        weather: ``clear``, ``overcast`` or ``rain`` (ambient light and contrast).
        jpeg_quality: JPEG compression of frames, ``None`` for none.
    """

    time_of_day_h: float = 12.0
    exposure: ExposureSpec = field(default_factory=ExposureSpec)
    sun: SunSpec = field(default_factory=SunSpec)
    led_flicker: FlickerSpec = field(default_factory=FlickerSpec)
    localization_noise: LocalizationNoise = field(default_factory=LocalizationNoise)
    weather: Literal["clear", "overcast", "rain"] = "clear"
    jpeg_quality: Optional[int] = None

    def __post_init__(self) -> None:
        if not 0.0 <= self.time_of_day_h <= 24.0:
            raise ValueError(f"time_of_day_h {self.time_of_day_h} is outside 0..24")
        if self.jpeg_quality is not None and not 1 <= self.jpeg_quality <= 100:
            raise ValueError("jpeg_quality must be 1..100")



@dataclass(frozen=True)
class ConditionTweaks:
    """Single condition values set on top of a scene's conditions and preset (suite cases, the search).

    Attributes (``None`` leaves the value as it is):
        time_of_day_h: local solar time [h] (22.5 is night).
        ev_offset: added to the exposure's ``ev_mean`` [EV stops]; the exposure becomes constant.
        sun_azimuth_deg, sun_elevation_deg: the sun's direction [deg].
        flicker_duty: LED PWM duty cycle in (0, 1] (flicker on at its ``pwm_hz``).
    """

    time_of_day_h: Optional[float] = None
    ev_offset: Optional[float] = None
    sun_azimuth_deg: Optional[float] = None
    sun_elevation_deg: Optional[float] = None
    flicker_duty: Optional[float] = None

    def apply(self, cond: "Conditions") -> "Conditions":
        """``cond`` with these values set."""
        if self.time_of_day_h is not None:
            cond = replace(cond, time_of_day_h=float(self.time_of_day_h))
        if self.ev_offset is not None:
            ev = cond.exposure.ev_mean + float(self.ev_offset)
            cond = replace(cond, exposure=replace(cond.exposure, mode="constant", ev_mean=ev))
        if self.sun_azimuth_deg is not None or self.sun_elevation_deg is not None:
            az = cond.sun.azimuth_deg if self.sun_azimuth_deg is None else float(self.sun_azimuth_deg)
            el = cond.sun.elevation_deg if self.sun_elevation_deg is None else float(self.sun_elevation_deg)
            cond = replace(cond, sun=SunSpec(azimuth_deg=az, elevation_deg=el))
        if self.flicker_duty is not None:
            cond = replace(cond, led_flicker=replace(cond.led_flicker, enabled=True, duty=float(self.flicker_duty)))
        return cond

    @property
    def empty(self) -> bool:
        return all(v is None for v in vars(self).values())

@dataclass(frozen=True)
class SceneSpec:
    """Contents of one ``scene.yaml``.

    ``ego: None`` (the default for networks loaded by path) lets tlsim choose a seeded
    route through at least one signalized junction. ``cameras`` is the ego's camera rig
    (:func:`tlsim.render.rig.parse_cameras`; ``None``: the wide camera), which an episode's own
    ``cameras`` replaces.
    """

    name: str
    network: NetworkSpec
    ego: Optional[EgoRoute] = None
    description: str = ""
    traffic: TrafficSpec = field(default_factory=TrafficSpec)
    signals: SignalsSpec = field(default_factory=SignalsSpec)
    occluders: tuple[Occluder, ...] = ()
    conditions: Conditions = field(default_factory=Conditions)
    duration_s: float = 90.0
    cameras: Any = None

    def __post_init__(self) -> None:
        if self.duration_s <= 0:
            raise ConfigError(f"scene {self.name}: duration_s must be > 0", "set a positive duration_s")
        if isinstance(self.cameras, list):
            object.__setattr__(self, "cameras", tuple(self.cameras))
        parse_cameras(self.cameras, f"scene {self.name}: cameras")  # a bad rig fails at load
