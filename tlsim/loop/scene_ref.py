"""Scene references: the text a user writes for a scene, and the scene it loads.

Forms: a scene name (``cross4``), a folder, ``scene.yaml``, ``.sumocfg`` or ``.net.xml`` path
(:func:`tlsim.scenes.load_scene`), ``game:NAME.sumocfg`` (a network shipped with SUMO under
``tools/game``) and ``netgenerate:NAME`` (a generated grid of :data:`NETGENERATE`).
"""

from __future__ import annotations

import hashlib
import subprocess
from pathlib import Path
from typing import Optional

from tlsim import sumo_home
from tlsim.errors import SceneError
from tlsim.scenes import Scene, load_scene
from tlsim.scenes.random_traffic import cache_dir

#: netgenerate grids a scene reference can name as ``netgenerate:NAME``: arguments of ``netgenerate``.
NETGENERATE = {
    "grid3": [
        "--grid",
        "--grid.number",
        "3",
        "--grid.length",
        "200",
        "--default.lanenumber",
        "2",
        "--tls.guess",
        "true",
        "--no-turnarounds",
        "true",
        "--seed",
        "0",
    ],
}


def netgenerate_net(name: str, cache: Optional[Path] = None) -> Path:
    """Build (once, cached by its arguments) the netgenerate network ``name`` of :data:`NETGENERATE`."""
    if name not in NETGENERATE:
        raise SceneError(f"unknown netgenerate network '{name}'", f"use one of: {', '.join(NETGENERATE)}")
    args = NETGENERATE[name]
    key = hashlib.sha256(" ".join(args).encode()).hexdigest()[:12]
    out = (cache or cache_dir()) / "netgenerate" / f"{name}-{key}.net.xml"
    if not out.is_file():
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.name}.{id(out)}.tmp.net.xml")
        proc = subprocess.run(
            [str(sumo_home.binary("netgenerate")), *args, "--output-file", str(tmp)],
            capture_output=True,
            text=True,
            env=sumo_home.environment(),
        )
        if proc.returncode != 0:
            raise SceneError(
                f"netgenerate {name} failed: {proc.stderr.strip().splitlines()[-1:]}", "check the SUMO install"
            )
        tmp.replace(out)  # atomic: parallel workers may build it at once
    return out


def load_scene_ref(text: str) -> Scene:
    """The scene ``text`` names (see the module docstring); errors are :class:`SceneError`."""
    if text.startswith("game:"):
        return load_scene(str(sumo_home.game_dir() / text[5:]))
    if text.startswith("netgenerate:"):
        return load_scene(str(netgenerate_net(text[12:])))
    return load_scene(text)
