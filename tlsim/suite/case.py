"""One regression case: a scene plus overrides, the expected outcome and what it must exercise.

A case is one YAML file under ``tests/regression/`` (any depth), loaded strictly (an unknown key
is an error naming the key, the file and the closest valid key). Example::

    name: cross4_red_arrival
    description: northbound straight, arrives at red
    scene: cross4                      # scene name, path (relative to the case file), game:NAME.sumocfg, netgenerate:grid3
    seed: 0
    agent: stop_line                   # agents/NAME.py, or a path to an agent .py (relative to the case file)
    perception: gt-boxes               # none, truth, noisy, gt-boxes, vitlr1, vitlr3, vitlr5, or a recognizer .py
    perception_args: {}                # make_recognizer(**perception_args) of a recognizer file (relative to the case)
    backend: rknn                      # ViTLR runtime (ignored without a ViTLR or a recognizer file)
    group: nominal                     # condition group of the matrix report
    fast: true                         # part of the fast subset (``make test``)
    duration_s: 30
    ego: {depart_s: 45.0}              # fields override the scene's ego route
    conditions: {preset: night, localization_noise: {offset_lat_m: 1.0}}
    occluders: [{kind: tree, lane: S_in_0, pos_m: 280, lateral_m: -3.4}]   # added to the scene's
    extra_routes: [trucks.rou.xml]     # more SUMO vehicles (relative to the case file)
    map: {remove_signals: [C]}         # the HD map lacks these traffic lights' heads
    exercises: {arrival: red}          # checked from the episode: the case tests what it says
    cameras: rig                       # wide, rig (wide + telephoto), wide,tele; default: the scene's
    camera_mode: select                # with a rig: select (one camera per frame by the map) or both
    leader: {behaviour: runs_red, gap_m: 20}   # a vehicle ahead that runs_red, runs_yellow or stops_hard
    traffic_scale: 0.5                 # SUMO --scale of the scene's traffic (0: none)
    timeout_s: 900                     # wall-clock limit of the case (default: from duration and perception)
    unreproducible: "why"              # a documented reason the outcome varies run to run (--repeat)
    expect: {red_violations: 0, stopped_correctly: ">=1"}

Times are seconds, distances metres.
"""

from __future__ import annotations

import difflib
import hashlib
import os
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, Optional, Union

from tlsim.config import from_dict, load_yaml
from tlsim.errors import ConfigError
from tlsim.loop.names import canonical_perception
from tlsim.loop.spec import EgoOverride
from tlsim.scenes.schema import ConditionTweaks, LocalizationNoise, Occluder
from tlsim.traffic.leader import LeaderSpec

#: Condition groups of the matrix report (the rows' second key).
#: ``found``: cases written by a search (:mod:`tlsim.search`), kept visible as a class.
GROUPS = ("nominal", "neighbour", "occlusion", "lighting", "localization", "edge", "found")

#: Metrics an ``expect`` entry may name (counts from the judge, plus score and completion in 0..1,
#: and the selector's false-go frames: :mod:`tlsim.selector.falsego`). A result's metrics also
#: report, not for ``expect``, ``selector_accuracy``, ``green_start_delay_median_s`` and
#: ``selector_accuracy_by_distance`` (``{"0-50": accuracy or None, ...}``, per distance bin).
METRICS = (
    "red_violations",
    "amber_violations",
    "stopped_correctly",
    "false_stops",
    "collisions",
    "hard_brakes",
    "score",
    "route_completion",
    "false_go_frames",
)

Arrival = Literal["red", "green", "red_to_green", "yellow_inside_dilemma", "yellow_outside_dilemma"]

_EXPECT = re.compile(r"^\s*(==|>=|<=|>|<|!=)?\s*(-?\d+(?:\.\d+)?)\s*$")


@dataclass(frozen=True)
class CaseConditions:
    """Sensing conditions: a preset from :mod:`tlsim.render.presets` and a localization error model.

    Attributes:
        preset: ``day``, ``night``, ``glare``, ... applied on top of the scene's conditions.
        localization_noise: replaces the scene's model (keys not given take their defaults).
        time_of_day_h, ev_offset, sun_azimuth_deg, sun_elevation_deg, flicker_duty: single values
            set after the preset (:class:`~tlsim.scenes.schema.ConditionTweaks`).
    """

    preset: Optional[str] = None
    localization_noise: Optional[LocalizationNoise] = None
    time_of_day_h: Optional[float] = None
    ev_offset: Optional[float] = None
    sun_azimuth_deg: Optional[float] = None
    sun_elevation_deg: Optional[float] = None
    flicker_duty: Optional[float] = None

    def tweaks(self) -> Optional[ConditionTweaks]:
        """The single values as :class:`ConditionTweaks`, or ``None`` when none is set."""
        t = ConditionTweaks(
            self.time_of_day_h, self.ev_offset, self.sun_azimuth_deg, self.sun_elevation_deg, self.flicker_duty
        )
        return None if t.empty else t


@dataclass(frozen=True)
class MapEdits:
    """Changes to the HD map the selector sees (the world and the judge keep the full map).

    Attributes:
        remove_signals: traffic light ids whose signal heads are missing from the map.
    """

    remove_signals: tuple[str, ...] = ()


@dataclass(frozen=True)
class Exercises:
    """What the episode must show for the case to be meaningful (checked from its records).

    Attributes:
        arrival: the ego's first governing signal at arrival: ``red`` (red when the ego is 60 m
            out), ``green`` (green from 60 m until the crossing, if any), ``red_to_green`` (red at 60 m,
            crossed on green), ``yellow_inside_dilemma`` / ``yellow_outside_dilemma`` (yellow onset
            seen while the ego approached, where it could not / could stop comfortably).
        neighbour_state: the state of another lane's signal at the same stop-line edge while the
            ego approached (e.g. ``red`` for the left arrow while the ego's straight is green).
        occluded_head: a governing head was hidden (visibility < 0.5) within 100 m of the line.
        red_after_crossing: the crossed link turned red after the ego crossed on green/yellow.
        in_junction_at_red: the ego was still inside the junction when its link turned red.
        stopped_past_line: the ego came to a stop with its bumper past the line (0..4 m).
        selector_blind: the selector never output a colour for the governing signal.
        localization_lat_m, localization_yaw_rad: the estimate's mean lateral [m] / yaw [rad] error
            over the episode is at least this large in magnitude.
    """

    arrival: Optional[Arrival] = None
    neighbour_state: Optional[Literal["red", "green"]] = None
    occluded_head: bool = False
    red_after_crossing: bool = False
    in_junction_at_red: bool = False
    stopped_past_line: bool = False
    selector_blind: bool = False
    localization_lat_m: Optional[float] = None
    localization_yaw_rad: Optional[float] = None


@dataclass(frozen=True)
class CaseSpec:
    """Contents of one case YAML (see the module docstring)."""

    name: str
    scene: str
    expect: dict[str, Union[int, float, str]]
    description: str = ""
    seed: int = 0
    agent: str = "stop_line"
    agent_args: dict[str, float] = field(default_factory=dict)
    perception: str = "gt-boxes"
    perception_args: dict[str, Any] = field(default_factory=dict)
    backend: str = "rknn"
    group: Literal["nominal", "neighbour", "occlusion", "lighting", "localization", "edge", "found"] = "nominal"
    tags: tuple[str, ...] = ()
    fast: bool = False
    duration_s: Optional[float] = None
    ego: EgoOverride = field(default_factory=EgoOverride)
    conditions: CaseConditions = field(default_factory=CaseConditions)
    occluders: tuple[Occluder, ...] = ()
    extra_routes: tuple[str, ...] = ()
    map: MapEdits = field(default_factory=MapEdits)
    exercises: Exercises = field(default_factory=Exercises)
    cameras: Optional[str] = None
    camera_mode: str = "select"
    leader: Optional[LeaderSpec] = None
    traffic_scale: Optional[float] = None
    timeout_s: Optional[float] = None
    unreproducible: Optional[str] = None

    def __post_init__(self) -> None:
        if not re.fullmatch(r"[A-Za-z0-9_.-]+", self.name):
            raise ValueError(f"name {self.name!r} must be letters, digits, '_', '-' or '.' (it names files)")
        if self.duration_s is not None and self.duration_s <= 0:
            raise ValueError("duration_s must be > 0")
        if self.timeout_s is not None and not 0 < self.timeout_s < float("inf"):
            raise ValueError("timeout_s must be a finite number of seconds > 0")
        for key, value in self.expect.items():
            if key not in METRICS:
                close = difflib.get_close_matches(key, METRICS, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise ValueError(f"expect: unknown metric '{key}'{hint}; valid: {', '.join(METRICS)}")
            parse_expectation(value)


@dataclass(frozen=True)
class Case:
    """A loaded case: its spec, the file it came from and a hash of that file's content."""

    spec: CaseSpec
    path: Path
    digest: str

    @property
    def name(self) -> str:
        return self.spec.name

    def resolve(self, rel: str) -> Path:
        """A path named in the case, relative to the case file."""
        return (self.path.parent / rel).resolve()


def parse_expectation(value) -> tuple[str, float]:
    """``0`` -> ``("==", 0)``; ``">=1"`` -> ``(">=", 1)``. Raises ValueError on anything else."""
    if isinstance(value, bool):
        raise ValueError(f"expectation {value!r} is not a number or a comparison like '>=1'")
    if isinstance(value, (int, float)):
        return "==", float(value)
    m = _EXPECT.match(str(value))
    if not m:
        raise ValueError(f"expectation {value!r} is not a number or a comparison like '>=1'")
    return m.group(1) or "==", float(m.group(2))


def check_expectation(value: float, expected) -> bool:
    """Does ``value`` meet ``expected`` (as written in the YAML)?"""
    op, x = parse_expectation(expected)
    return {"==": value == x, "!=": value != x, ">=": value >= x, "<=": value <= x, ">": value > x, "<": value < x}[op]


def load_case(path: str | os.PathLike) -> Case:
    """Load one case file strictly; errors are :class:`ConfigError` naming the file."""
    path = Path(path)
    data = load_yaml(path)
    spec = from_dict(CaseSpec, data, source=str(path))
    # Old perception names still load, with a deprecation line; filters and reports see the new one.
    spec = replace(spec, perception=canonical_perception(spec.perception, "cli", str(path)))
    # The digest covers the files the case pulls in too, so editing a route file reruns the case.
    h = hashlib.sha256(path.read_bytes())
    for rel in spec.extra_routes:
        extra = path.parent / rel
        h.update(extra.read_bytes() if extra.is_file() else rel.encode())
    digest = h.hexdigest()[:16]
    return Case(spec, path.resolve(), digest)


def load_cases(root: str | os.PathLike) -> list[Case]:
    """Every ``*.yaml`` under ``root`` (``baseline.json`` and other files are ignored), sorted by name.

    Raises:
        ConfigError: a malformed case, or two cases with the same name.
    """
    root = Path(root)
    if not root.is_dir():
        raise ConfigError(f"case folder {root} does not exist", "pass the folder holding the case YAML files")
    cases = [load_case(p) for p in sorted(root.rglob("*.yaml"))]
    seen: dict[str, Path] = {}
    for case in cases:
        if case.name in seen:
            raise ConfigError(
                f"{case.path}: case name '{case.name}' is also used by {seen[case.name]}",
                "give every case a unique name",
            )
        seen[case.name] = case.path
    return sorted(cases, key=lambda c: c.name)
