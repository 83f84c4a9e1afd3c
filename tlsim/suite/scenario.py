"""Turn a case into a closed-loop episode: resolve the scene, apply the overrides, run, keep evidence.

Everything here runs inside one worker process (libsumo allows one simulation per process).
"""

from __future__ import annotations

import hashlib
import subprocess
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Optional

import numpy as np

from tlsim.errors import SceneError
from tlsim.loop import ClosedLoop
from tlsim.scenes.loader import Scene
from tlsim.scenes.schema import Conditions, EgoRoute
from tlsim.suite.case import Case

#: netgenerate grids a case can name as ``netgenerate:NAME``: arguments of ``netgenerate``.
NETGENERATE = {
    "grid3": ["--grid", "--grid.number", "3", "--grid.length", "200", "--default.lanenumber", "2",
              "--tls.guess", "true", "--no-turnarounds", "true", "--seed", "0"],
}


def netgenerate_net(name: str, cache: Optional[Path] = None) -> Path:
    """Build (once, cached by its arguments) the netgenerate network ``name`` of :data:`NETGENERATE`."""
    from tlsim import sumo_home
    from tlsim.scenes.random_traffic import cache_dir

    if name not in NETGENERATE:
        raise SceneError(f"unknown netgenerate network '{name}'", f"use one of: {', '.join(NETGENERATE)}")
    args = NETGENERATE[name]
    key = hashlib.sha256(" ".join(args).encode()).hexdigest()[:12]
    out = (cache or cache_dir()) / "netgenerate" / f"{name}-{key}.net.xml"
    if not out.is_file():
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.name}.{id(out)}.tmp.net.xml")
        proc = subprocess.run([str(sumo_home.binary("netgenerate")), *args, "--output-file", str(tmp)],
                              capture_output=True, text=True, env=sumo_home.environment())
        if proc.returncode != 0:
            raise SceneError(f"netgenerate {name} failed: {proc.stderr.strip().splitlines()[-1:]}", "check the SUMO install")
        tmp.replace(out)  # atomic: parallel workers may build it at once
    return out


def resolve_scene(case: Case) -> Scene:
    """The case's scene with its occluders and extra routes added.

    ``scene`` forms: a scene name (``cross4``), ``game:NAME.sumocfg`` (a network shipped with SUMO under
    ``tools/game``), ``netgenerate:NAME`` (see :data:`NETGENERATE`), or a path relative to the case file.
    """
    from tlsim import sumo_home
    from tlsim.scenes import load_scene

    spec = case.spec
    text = spec.scene
    if text.startswith("game:"):
        scene = load_scene(str(sumo_home.game_dir() / text[5:]))
    elif text.startswith("netgenerate:"):
        scene = load_scene(str(netgenerate_net(text[12:])))
    elif "/" in text or text.endswith((".yaml", ".sumocfg", ".xml")):
        scene = load_scene(str(case.resolve(text)))
    else:
        scene = load_scene(text)
    if spec.occluders:
        scene = replace(scene, spec=replace(scene.spec, occluders=scene.spec.occluders + spec.occluders))
    if spec.extra_routes:
        extra = []
        for rel in spec.extra_routes:
            path = case.resolve(rel)
            if not path.is_file():
                raise SceneError(f"{case.path}: extra_routes file {path} does not exist", "fix the path (relative to the case file)")
            extra.append(path)
        # Extra route files come first, so they cannot hide the scene's own demand.
        scene = replace(scene, route_files=scene.route_files + tuple(extra))
    return scene


def ego_route(case: Case, scene: Scene, hdmap) -> EgoRoute:
    """The scene's ego route (or the seeded auto route), with the case's overrides."""
    from tlsim.hdmap.routes import auto_ego_route

    base = scene.spec.ego or auto_ego_route(hdmap, case.spec.seed)
    changes = {k: v for k, v in vars(case.spec.ego).items() if v is not None}
    return replace(base, **changes)


def conditions(case: Case, scene: Scene, hdmap, ego: EgoRoute) -> Conditions:
    """The scene's conditions with the case's preset and localization model applied."""
    from tlsim.render.presets import apply_preset

    cond = scene.spec.conditions
    if case.spec.conditions.preset:
        # Glare puts the sun ahead of the ego: its heading at the end of its start lane.
        heading = hdmap.lanes[ego.start_lane].heading_at_end() if ego.start_lane in hdmap.lanes else 0.0
        cond = apply_preset(case.spec.conditions.preset, cond, heading)
    if case.spec.conditions.localization_noise is not None:
        cond = replace(cond, localization_noise=case.spec.conditions.localization_noise)
    return cond


class SuiteLoop(ClosedLoop):
    """:class:`ClosedLoop` with the suite's two knobs, both outside the loop's internals.

    Args:
        removed_signals: traffic lights whose heads the selector's map lacks (the world still shows
            them and the judge still scores them): the selector then has nothing to project.
        (the rest as :class:`ClosedLoop`)

    It also keeps the localization error of every step and the first governing stop line, as
    evidence for the case's checks.
    """

    def __init__(self, *args, removed_signals: tuple[str, ...] = (), **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.removed_signals = frozenset(removed_signals)
        self.loc_errors: list[np.ndarray] = []
        self.first_stop = None

    def reset(self) -> None:
        super().reset()
        self.loc_errors = []
        self.first_stop = self.governing()

    def governing(self):
        stop = super().governing()
        if stop is not None and stop.link.tls_id in self.removed_signals:
            stop = replace(stop, heads=())
        return stop

    def observe(self):
        obs = super().observe()
        self.loc_errors.append(np.array(self.localizer.last_error, dtype=float))
        return obs


@dataclass
class Evidence:
    """What the progress callback saw, beyond the step records (frames are dropped after it)."""

    thumbnail: Optional[np.ndarray] = None
    occluded_frames: int = 0
    min_visibility: Optional[float] = None
    frames: int = 0
    flickered_dark: int = 0
    extra: dict = field(default_factory=dict)
