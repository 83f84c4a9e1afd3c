"""The search space: a YAML over one case's parameters, and how a trial's values become a case.

Example (``space.yaml``)::

    objective: red_margin_m          # a margin of tlsim.judge.margins, minimised; below 0 is a violation
    parameters:
      ego.depart_s: {range: [10, 40]}                 # floats: [lo, hi]; add log: true for a log scale
      ego.depart_speed_mps: {range: [8, 16]}
      seed: {int: [0, 1000]}                          # integers: [lo, hi], both included
      conditions.preset: {choice: [day, night, glare]}
      conditions.ev_offset: {range: [-2, 2]}
      conditions.sun_elevation_deg: {range: [2, 40]}
      conditions.flicker_duty: {range: [0.2, 1.0]}
      conditions.localization_noise.offset_lat_m: {range: [-1, 1]}
      occluders.0.pos_m: {range: [150, 280]}          # list items by index (the case must have item 0)
      leader.behaviour: {choice: [runs_red, stops_hard]}
      leader.gap_m: {range: [8, 40]}
      traffic_scale: {range: [0.2, 2.0]}

A parameter is a dotted path into the case YAML (any field of :class:`~tlsim.suite.case.CaseSpec`);
a trial sets each path to its value (creating the mapping on the way) and the result must still be
a valid case. The case's own value at a path is the parameter's *nominal* value (``None`` where the
case leaves it unset): the reduction of a failure moves parameters back to it.
"""

from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

from tlsim.config import load_yaml
from tlsim.errors import ConfigError
from tlsim.judge.margins import MARGINS

#: Objectives: the margins, each minimised.
OBJECTIVES = tuple(MARGINS)


@dataclass(frozen=True)
class Parameter:
    """One searched value: ``kind`` is ``float`` (``low``..``high``, ``log``), ``int`` or ``choice``."""

    path: str
    kind: str
    low: Optional[float] = None
    high: Optional[float] = None
    log: bool = False
    choices: tuple = ()

    def suggest(self, trial) -> Any:
        """This parameter's value in an Optuna trial (define-by-run, the same on every backend)."""
        if self.kind == "float":
            return trial.suggest_float(self.path, self.low, self.high, log=self.log)
        if self.kind == "int":
            return trial.suggest_int(self.path, int(self.low), int(self.high))
        return trial.suggest_categorical(self.path, list(self.choices))


@dataclass(frozen=True)
class SearchSpace:
    """The parsed space file."""

    objective: str
    parameters: tuple[Parameter, ...]
    source: str = ""

    def suggest(self, trial) -> dict:
        """Every parameter's value for ``trial``, by path."""
        return {p.path: p.suggest(trial) for p in self.parameters}


def _parameter(path: str, spec: Any, where: str) -> Parameter:
    if not isinstance(spec, dict) or len(set(spec) & {"range", "int", "choice"}) != 1:
        raise ConfigError(f"{where}: parameter '{path}' needs one of range, int or choice", "e.g. {range: [10, 40]}")
    unknown = set(spec) - {"range", "int", "choice", "log"}
    if unknown:
        raise ConfigError(
            f"{where}: parameter '{path}' has unknown key(s) {sorted(unknown)}", "use range/int/choice/log"
        )
    if "choice" in spec:
        choices = spec["choice"]
        if not isinstance(choices, list) or not choices:
            raise ConfigError(f"{where}: '{path}' choice must be a non-empty list", "e.g. {choice: [day, night]}")
        return Parameter(path, "choice", choices=tuple(choices))
    key = "range" if "range" in spec else "int"
    bounds = spec[key]
    ok = isinstance(bounds, list) and len(bounds) == 2 and all(isinstance(b, (int, float)) for b in bounds)
    if not ok or not all(math.isfinite(b) for b in bounds) or bounds[0] >= bounds[1]:
        raise ConfigError(f"{where}: '{path}' {key} must be [lo, hi] with lo < hi", f"e.g. {{{key}: [0, 10]}}")
    log = bool(spec.get("log", False))
    if log and bounds[0] <= 0:
        raise ConfigError(f"{where}: '{path}' log scale needs lo > 0", "raise lo or drop log: true")
    return Parameter(path, "float" if key == "range" else "int", float(bounds[0]), float(bounds[1]), log)


def load_space(path: str | Path) -> SearchSpace:
    """Read a space file; errors are :class:`ConfigError` naming the file and the fix."""
    data = load_yaml(Path(path))
    where = str(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{where}: not a mapping", "write objective: and parameters:")
    unknown = set(data) - {"objective", "parameters"}
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {sorted(unknown)}", "the keys are objective and parameters")
    objective = data.get("objective", "red_margin_m")
    if objective not in OBJECTIVES:
        close = difflib.get_close_matches(str(objective), OBJECTIVES, n=1)
        hint = f"did you mean '{close[0]}'?" if close else f"use one of: {', '.join(OBJECTIVES)}"
        raise ConfigError(f"{where}: objective '{objective}' is not a margin", hint)
    params = data.get("parameters")
    if not isinstance(params, dict) or not params:
        raise ConfigError(f"{where}: no parameters", "add parameters: {ego.depart_s: {range: [10, 40]}}")
    return SearchSpace(objective, tuple(_parameter(str(k), v, where) for k, v in params.items()), where)


def get_path(data: Any, path: str) -> Any:
    """The value at dotted ``path`` in nested dicts/lists, or ``None`` where it is not set."""
    node = data
    for key in path.split("."):
        if isinstance(node, list) and key.isdigit() and int(key) < len(node):
            node = node[int(key)]
        elif isinstance(node, dict) and key in node:
            node = node[key]
        else:
            return None
    return node


def set_path(data: dict, path: str, value: Any) -> dict:
    """A deep copy of ``data`` with ``value`` at dotted ``path`` (``None`` removes the key)."""
    out = copy.deepcopy(data)
    keys = path.split(".")
    node = out
    for i, key in enumerate(keys[:-1]):
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                raise ConfigError(
                    f"parameter '{path}': the case has no item {key} in {'.'.join(keys[:i]) or 'it'}",
                    "search an item the case defines",
                )
            node = node[int(key)]
        else:
            if node.get(key) is None:
                node[key] = {}
            node = node[key]
    last = keys[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ConfigError(f"parameter '{path}': no item {last}", "search an item the case defines")
        node[int(last)] = value
    elif value is None:
        node.pop(last, None)
    else:
        node[last] = value
    return out


def apply(case_data: dict, values: dict) -> dict:
    """The case YAML data with every ``{path: value}`` set."""
    out = case_data
    for path, value in values.items():
        out = set_path(out, path, value)
    return out


def nominal(case_data: dict, space: SearchSpace) -> dict:
    """Each parameter's value in the case itself (``None``: unset there)."""
    return {p.path: get_path(case_data, p.path) for p in space.parameters}
