"""Loading a user's Python file (an agent, a recognizer) by path. This runs the file's code."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Callable

from tlsim.errors import TlsimError


def load_factory(path: Path, kind: str, factory: str) -> Callable:
    """The function ``factory`` of the file at ``path`` (a ``kind`` such as ``agent``), imported afresh.

    Raises:
        TlsimError: the file fails to import, or defines no callable ``factory``.
    """
    spec = importlib.util.spec_from_file_location(f"tlsim_{kind}_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as err:
        raise TlsimError(
            f"{kind} file {path} failed to load: {type(err).__name__}: {err}", f"fix the {kind} file"
        ) from None
    fn = getattr(module, factory, None)
    if not callable(fn):
        raise TlsimError(
            f"{kind} file {path} defines no {factory}()", f"add def {factory}(**kwargs) returning the {kind}"
        )
    return fn
