"""Build a scene's ``.net.xml`` from its SUMO plain XML with ``netconvert``."""

from __future__ import annotations

import os
import subprocess
import tempfile
from pathlib import Path

from tlsim import sumo_home
from tlsim.errors import SceneError
from tlsim.scenes.loader import Scene

#: Options every scene is built with; ``network.netconvert_options`` adds to these.
BASE_OPTIONS = (
    "--no-turnarounds", "true",
    "--offset.disable-normalization", "true",
    "--junctions.corner-detail", "5",
    "--tls.discard-simple", "false",
)


def netconvert_command(scene: Scene, output: Path) -> list[str]:
    """The netconvert command line that builds ``scene``'s network into ``output``."""
    plain = scene.spec.network.plain
    if plain is None:
        raise SceneError(f"scene {scene.name}: no network.plain sources in scene.yaml", "add network.plain (nodes, edges, ...) or use the .net.xml as given")
    cmd = [str(sumo_home.binary("netconvert"))]
    for flag, rel in (("--node-files", plain.nodes), ("--edge-files", plain.edges),
                      ("--connection-files", plain.connections), ("--tllogic-files", plain.tllogic)):
        if rel:
            path = scene.resolve(rel)
            if not path.is_file():
                raise SceneError(f"scene {scene.name}: plain file {path} does not exist", "restore it or fix network.plain in scene.yaml")
            cmd += [flag, rel]
    cmd += list(BASE_OPTIONS) + list(scene.spec.network.netconvert_options)
    cmd += ["--output-file", str(output)]
    return cmd


def _strip_generated_comment(text: str) -> str:
    # netconvert's header holds a timestamp and the temp file name; without it a
    # rebuild from unchanged sources gives byte-identical output.
    start = text.find("<!-- generated on")
    if start < 0:
        return text
    end = text.find("-->", start)
    return text[:start] + text[end + 3:].lstrip("\n")


def build_scene(scene: Scene) -> Path:
    """Rebuild the scene's network atomically; returns the ``.net.xml`` path.

    netconvert writes to a temp file next to the target, renamed only on success,
    so a failed build leaves the committed network untouched.
    """
    target = scene.resolve(scene.spec.network.net)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp.net.xml", dir=target.parent)
    os.close(fd)
    try:
        proc = subprocess.run(netconvert_command(scene, Path(os.path.basename(tmp))), capture_output=True, text=True,
                              env=sumo_home.environment(), cwd=scene.root)
        if proc.returncode != 0:
            lines = [ln for ln in (proc.stderr or proc.stdout).splitlines() if ln.startswith("Error")]
            msg = lines[0] if lines else (proc.stderr.strip().splitlines() or ["unknown error"])[-1]
            raise SceneError(f"netconvert failed for scene {scene.name}: {msg}", "fix the plain XML named in the message")
        Path(tmp).write_text(_strip_generated_comment(Path(tmp).read_text()))
        os.replace(tmp, target)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target
