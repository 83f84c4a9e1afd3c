"""A failure found by the search, made small and written down as a regression case.

Reduction (delta debugging, one parameter at a time): starting from the failing trial's values,
each parameter in turn goes back to the case's nominal value; the change is kept when the
episode still shows every violation the trial showed, and undone when it does not. What remains
is the set of departures from the nominal case that the failure needs. The case written from it expects the safe outcome
(``red_violations: 0`` for a red margin, and so on), so it fails in the suite until the stack is
fixed, and a comment says which search found it and with what margin.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path
from typing import Callable

import yaml

from tlsim.config import load_yaml
from tlsim.fsutil import atomic_write_text
from tlsim.search.space import apply

#: The judge count each objective's violation shows up in, and the expectation a found case gets.
EXPECT = {
    "red_margin_m": {"red_violations": 0},
    "amber_margin_m": {"amber_violations": 0},
    "false_stop_margin_s": {"false_stops": 0},
    "gap_margin_m": {"collisions": 0},
    "false_go_margin_s": {"false_go_frames": 0},
}


def reduce_failure(values: dict, nominal: dict, still_fails: Callable[[dict], tuple[bool, dict]]) -> tuple[dict, list]:
    """The smallest departure from ``nominal`` that keeps ``values`` failing, one parameter at a time.

    Args:
        values: the failing trial's ``{path: value}``.
        nominal: the case's own value per path (``None``: unset).
        still_fails: runs an episode with the given values; returns ``(violates, trial result)``.

    Returns:
        ``(reduced values, steps)``; ``steps`` records each attempt (path, kept, margin).
    """
    current = dict(values)
    steps = []
    for path in list(values):
        if current[path] == nominal.get(path):
            continue
        attempt = {**current, path: nominal.get(path)}
        fails, result = still_fails(attempt)
        steps.append({"path": path, "to": nominal.get(path), "still_fails": fails, "margin": result.get("margin")})
        if fails:
            current = attempt
    return current, steps


def _path_like(text) -> bool:
    return isinstance(text, str) and ("/" in text or text.endswith((".py", ".yaml", ".sumocfg", ".xml")))


def rebase_paths(data: dict, src_dir: Path, dst_dir: Path) -> dict:
    """``data`` with the files a case names (scene, agent, perception, extra routes) made relative
    to ``dst_dir`` instead of ``src_dir``, so the case still finds them from its new folder."""
    out = copy.deepcopy(data)

    def move(rel: str) -> str:
        return os.path.relpath((src_dir / rel).resolve(), dst_dir.resolve())

    for key in ("scene", "agent", "perception"):
        value = out.get(key)
        if _path_like(value) and not str(value).startswith(("game:", "netgenerate:")):
            out[key] = move(value)
    if out.get("extra_routes"):
        out["extra_routes"] = [move(r) for r in out["extra_routes"]]
    return out


def found_case(case_path: str, values: dict, name: str, violated: dict, how: str, folder: Path) -> str:
    """The YAML text of the regression case for a reduced failure, to live in ``folder``.

    ``violated``: ``{margin name: value}`` of the violations it shows (the objective's, and any
    other margin's); ``how`` is the command of the search that found it.
    """
    src = Path(case_path).resolve()
    data = rebase_paths(apply(load_yaml(src), values), src.parent, folder)
    data["name"] = name
    data["group"] = "found"
    data["tags"] = sorted(set(data.get("tags", [])) | {"found"})
    data["fast"] = False
    shown = ", ".join(f"{k} {v:.3f}" for k, v in sorted(violated.items()))
    data["description"] = f"Found by a search from {src.stem}: {shown}."
    data["expect"] = {}
    for key in sorted(violated):
        data["expect"].update(EXPECT[key])
    data.pop("exercises", None)  # the search changed the scenario: the original checks may not hold
    header = (
        f"# Found by tlsim.search: {how}\n"
        f"# {shown} (violations), reduced to the parameters it needs.\n"
        f"# expect is the safe outcome, so this case fails until the stack is fixed.\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False, allow_unicode=True)


def write_case(folder: Path, name: str, text: str) -> Path:
    path = folder / f"{name}.yaml"
    atomic_write_text(path, text)
    return path
