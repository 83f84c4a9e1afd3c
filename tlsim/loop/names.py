"""The one vocabulary of perceptions and backends, shared by the CLI, the env, suite cases and reports.

Perceptions (what produces the ego-lane signal state the planner sees):

==============  ======  =============================================================================
name            camera  meaning
==============  ======  =============================================================================
``none``        no      no perception: the selector sees no detections, so the planner sees UNKNOWN
                        (an agent that reads ground truth, such as ``oracle``, still gets it)
``truth``       no      the true ego-lane state, confidence 1
``noisy``       no      the fitted perception-error model (:mod:`tlsim.recognition.noise_model`)
``gt-boxes``    yes     the renderer's ground-truth boxes through the HD-map selector
``vitlr1/3/5``  yes     the trained ViTLR model ``models/vitlrN`` on a backend, through the selector
``PATH.py``     yes     a user's recognizer: a Python file exposing ``make_recognizer(**kw)``
==============  ======  =============================================================================

Backends (ViTLR runtimes): ``rknn`` (INT8 in rknn-toolkit2's simulator, the reference), ``int8``
(the same INT8 graph, with rknn's quantization parameters, as a QDQ model in onnxruntime),
``onnx`` (float, onnxruntime), ``torch``.

Old names are accepted for one version, with a deprecation line on stderr. ``oracle`` meant
ground-truth boxes in ``tlsim.run`` and suite cases, and the true state in the env, so its alias
depends on the front-end (``context``).
"""

from __future__ import annotations

import sys
from typing import Optional

from tlsim.errors import ConfigError

#: Perceptions with no camera: nothing is rendered for them (unless frames are asked for).
NO_CAMERA = ("none", "truth", "noisy")
#: ViTLR models by frame count, each a folder ``models/<name>``.
VITLR_MODELS = ("vitlr1", "vitlr3", "vitlr5")
PERCEPTIONS = NO_CAMERA + ("gt-boxes",) + VITLR_MODELS
BACKENDS = ("rknn", "onnx", "torch", "int8")

#: Front-ends whose old names differ: ``cli`` (``tlsim.run``, ``tlsim.bench``, suite YAML) and ``env``.
CONTEXTS = ("cli", "env")
_ALIASES = {
    "cli": {"oracle": "gt-boxes", "noisy-oracle": "noisy", "vitlr": "vitlr3"},
    "env": {"oracle": "truth", "noisy-oracle": "noisy", "vitlr": "vitlr3"},
}
_warned: set[tuple[str, str, str]] = set()


def is_plugin(name: str) -> bool:
    """Whether ``name`` is a path to a user's recognizer file rather than a built-in perception."""
    return name.endswith(".py")


def canonical_perception(name: str, context: str = "cli", source: str = "--perception") -> str:
    """The current name for ``name``; an old name prints one deprecation line (once per process).

    Args:
        name: a perception name, an old alias, or a path to a recognizer ``.py`` file.
        context: ``cli`` or ``env`` (see the module docstring: ``oracle`` differs between them).
        source: where the name came from, for the messages (``--perception``, a case file...).

    Raises:
        ConfigError: an unknown name, naming the valid ones.
    """
    if not isinstance(name, str):
        raise ConfigError(f"{source}: perception {name!r} is not a name", f"use one of: {', '.join(PERCEPTIONS)}")
    if name in PERCEPTIONS or is_plugin(name):
        return name
    new = _ALIASES[context].get(name)
    if new is None:
        raise ConfigError(
            f"{source}: unknown perception '{name}'",
            f"use one of: {', '.join(PERCEPTIONS)}, or a path to a recognizer .py file",
        )
    deprecated(f"perception '{name}'", f"'{new}'", source)
    return new


def check_backend(name: str, source: str = "--backend") -> str:
    """``name`` if it is a backend, else a :class:`ConfigError` naming the valid ones."""
    if name not in BACKENDS:
        raise ConfigError(f"{source}: unknown backend '{name}'", f"use one of: {', '.join(BACKENDS)}")
    return name


def uses_camera(perception: str) -> bool:
    """Whether ``perception`` (a current name) needs camera frames."""
    return perception not in NO_CAMERA


def uses_backend(perception: str) -> bool:
    """Whether ``backend`` means anything for ``perception``: a ViTLR model (a recognizer file gets
    its own arguments, ``perception_args``, instead)."""
    return perception in VITLR_MODELS


def deprecated(old: str, new: str, source: Optional[str] = None) -> None:
    """Print ``tlsim: ... is deprecated`` to stderr once per process for each old name."""
    key = (old, new, source or "")
    if key in _warned:
        return
    _warned.add(key)
    where = f" ({source})" if source else ""
    print(f"tlsim: {old}{where} is deprecated, use {new}; the old name goes in v0.3", file=sys.stderr)
