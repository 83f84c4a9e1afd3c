"""Random background traffic for networks that come without routes.

Uses SUMO's ``randomTrips.py`` (with ``--validate``, so every trip is routable)
and tlsim's vehicle-type mix. Output files are cached by content hash of the
network, the parameters and the seed, and written atomically.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
from pathlib import Path

from tlsim import sumo_home
from tlsim.errors import SceneError
from tlsim.fsutil import atomic_write_text
from tlsim.scenes.schema import RandomTraffic
from tlsim.seeding import sumo_seed

#: Vehicle types with real dimensions [m]; heights matter because they occlude signals.
VTYPES_XML = """<?xml version="1.0" encoding="UTF-8"?>
<additional>
    <vType id="car" vClass="passenger" length="4.5" width="1.8" height="1.5" color="0.7,0.7,0.75"/>
    <vType id="van" vClass="delivery" length="5.5" width="2.0" height="2.4" color="0.9,0.9,0.9"/>
    <vType id="truck" vClass="truck" length="12.0" width="2.5" height="3.8" accel="1.2" decel="4.0" maxSpeed="25"/>
    <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.2" accel="1.2" decel="4.0"/>
    <vTypeDistribution id="tlsim_mix" vTypes="car van truck bus" probabilities="0.72 0.12 0.10 0.06"/>
</additional>
"""


def cache_dir() -> Path:
    """``$TLSIM_CACHE`` or ``~/.cache/tlsim``."""
    return Path(os.environ.get("TLSIM_CACHE", Path.home() / ".cache" / "tlsim"))


def generate_random_traffic(net_file: Path, params: RandomTraffic, seed: int) -> tuple[Path, Path]:
    """Generate (or reuse) random trips for ``net_file``.

    Returns:
        ``(trips_file, vtypes_file)``: load the vtypes file as an additional file
        before the trips (SUMO routes trips at insertion time).
    """
    digest = hashlib.sha256()
    digest.update(Path(net_file).read_bytes())
    digest.update(repr((params, seed, VTYPES_XML)).encode())
    key = digest.hexdigest()[:16]
    out = cache_dir() / "traffic"
    trips = out / f"{key}.trips.xml"
    vtypes = out / "tlsim_vtypes.add.xml"
    if not vtypes.is_file() or vtypes.read_text() != VTYPES_XML:
        atomic_write_text(vtypes, VTYPES_XML)
    if trips.is_file():
        return trips, vtypes
    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f".{key}.{os.getpid()}.trips.xml"
    cmd = [
        sys.executable, str(sumo_home.tool("randomTrips.py")),
        "-n", str(net_file), "-o", str(tmp),
        "--seed", str(sumo_seed(seed)),
        "-b", "0", "-e", str(params.end_s), "-p", str(params.period_s),
        "--fringe-factor", str(params.fringe_factor),
        "--min-distance", str(params.min_distance_m),
        "--vclass", "passenger",
        "--trip-attributes", 'type="tlsim_mix" departLane="best" departSpeed="max"',
        "--additional-files", str(vtypes),
        "--validate",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=sumo_home.environment(), cwd=out)
    if proc.returncode != 0 or not tmp.is_file():
        detail = (proc.stderr or proc.stdout).strip().splitlines()
        raise SceneError(
            f"random traffic generation failed for {net_file}: {detail[-1] if detail else 'no output'}",
            "check that the network has routable roads for passenger cars",
        )
    os.replace(tmp, trips)
    for junk in out.glob(f".{key}.*"):
        junk.unlink(missing_ok=True)
    return trips, vtypes
