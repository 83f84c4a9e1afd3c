"""Resolve a scene name or path to a :class:`Scene`: its spec and absolute file paths.

Accepted forms:
- a scene name under ``scenes/`` (``cross4``),
- a scene folder or its ``scene.yaml``,
- a SUMO config (``x.sumocfg``): its net, route and additional files are used,
- a SUMO network (``x.net.xml`` or ``x.net.xml.gz``): random traffic is generated.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from tlsim.config import from_dict, load_yaml
from tlsim.errors import SceneError
from tlsim.scenes.schema import NetworkSpec, SceneSpec, TrafficSpec


@dataclass(frozen=True)
class Scene:
    """A resolved scene.

    Attributes:
        spec: the validated ``scene.yaml`` (or a default spec for networks given by path).
        root: folder relative paths in ``spec`` are resolved against.
        net_file: the SUMO network.
        route_files: SUMO route files; empty means random traffic must be generated.
        additional_files: SUMO additional files (e.g. signal programs) to load.
        source: what the user passed, for messages.
    """

    spec: SceneSpec
    root: Path
    net_file: Path
    route_files: tuple[Path, ...]
    additional_files: tuple[Path, ...]
    source: str

    @property
    def name(self) -> str:
        return self.spec.name

    def resolve(self, rel: str) -> Path:
        """Absolute path of a file named relative to the scene folder."""
        return (self.root / rel).resolve()


def scenes_dir() -> Path:
    """The folder of named scenes: ``$TLSIM_SCENES`` or the repository's ``scenes/``."""
    env = os.environ.get("TLSIM_SCENES")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2] / "scenes"


def available_scenes() -> list[str]:
    """Names of the scenes under :func:`scenes_dir` (folders with a ``scene.yaml``)."""
    root = scenes_dir()
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / "scene.yaml").is_file())


def load_scene(name_or_path: str | os.PathLike) -> Scene:
    """Load a scene by name or path (see the module docstring); errors are :class:`SceneError`."""
    text = str(name_or_path)
    path = Path(text)
    lower = text.lower()
    if lower.endswith(".sumocfg"):
        return _from_sumocfg(path, text)
    if lower.endswith(".net.xml") or lower.endswith(".net.xml.gz"):
        return _from_net(path, text)
    if path.is_dir():
        return _from_yaml(path / "scene.yaml", text)
    if path.name == "scene.yaml" or lower.endswith((".yaml", ".yml")):
        return _from_yaml(path, text)
    if os.sep not in text and "/" not in text:
        folder = scenes_dir() / text
        if (folder / "scene.yaml").is_file():
            return _from_yaml(folder / "scene.yaml", text)
        names = ", ".join(available_scenes()) or "none"
        raise SceneError(
            f"scene '{text}' not found in {scenes_dir()}",
            f"use one of: {names}; or pass a path to a scene folder, .sumocfg or .net.xml",
        )
    raise SceneError(f"scene path '{text}' does not exist", "pass an existing scene folder, scene.yaml, .sumocfg or .net.xml")


def _from_yaml(yaml_path: Path, source: str) -> Scene:
    if not yaml_path.is_file():
        raise SceneError(f"{yaml_path}: no scene.yaml there", "pass a scene folder that holds a scene.yaml")
    data = load_yaml(yaml_path)
    spec = from_dict(SceneSpec, data, source=str(yaml_path))
    root = yaml_path.parent.resolve()
    net = _existing(root / spec.network.net, f"{yaml_path}: network.net")
    routes = tuple(_existing(root / r, f"{yaml_path}: traffic.routes") for r in spec.traffic.routes)
    adds = tuple(_existing(root / a, f"{yaml_path}: network.additional") for a in spec.network.additional)
    return Scene(spec, root, net, routes, adds, source)


def _from_net(net_path: Path, source: str) -> Scene:
    net = _existing(net_path.resolve(), "network")
    spec = SceneSpec(name=_stem(net), network=NetworkSpec(net=str(net)), description=f"network {net}")
    return Scene(spec, net.parent, net, (), (), source)


def _from_sumocfg(cfg_path: Path, source: str) -> Scene:
    cfg = _existing(cfg_path.resolve(), "SUMO config")
    try:
        tree = ET.parse(cfg)
    except ET.ParseError as err:
        raise SceneError(f"{cfg}: malformed XML ({err})", "fix the XML syntax of the .sumocfg") from None
    root = tree.getroot()

    def values(key: str) -> list[str]:
        found = root.find(f".//{key}")
        if found is None:
            return []
        raw = found.get("value", "")
        return [v.strip() for v in raw.replace(" ", ",").split(",") if v.strip()]

    nets = values("net-file")
    if not nets:
        raise SceneError(f"{cfg}: no <net-file> in the config", "add <net-file value=\"x.net.xml\"/> to its <input>")
    base = cfg.parent
    net = _existing((base / nets[0]).resolve(), f"{cfg}: net-file")
    routes = tuple(_existing((base / r).resolve(), f"{cfg}: route-files") for r in values("route-files"))
    adds = tuple(_existing((base / a).resolve(), f"{cfg}: additional-files") for a in values("additional-files"))
    spec = SceneSpec(
        name=_stem(cfg),
        network=NetworkSpec(net=str(net), additional=tuple(str(a) for a in adds)),
        traffic=TrafficSpec(routes=tuple(str(r) for r in routes)),
        description=f"SUMO config {cfg}",
    )
    return Scene(spec, base, net, routes, adds, source)


def _existing(path: Path, what: str) -> Path:
    if not path.exists():
        raise SceneError(f"{what}: file {path} does not exist", "check the path, or rebuild the network with `python -m tlsim.scenes build NAME`")
    return path


def _stem(path: Path) -> str:
    name = path.name
    for suffix in (".net.xml.gz", ".net.xml", ".sumocfg"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return path.stem
