"""A user's recognizer loaded by path: ``--perception path/to/my_recognizer.py``.

The file defines ``make_recognizer(**kwargs)`` returning an object with ``reset()`` and
``infer(frame) -> list[Detection]`` (:class:`tlsim.recognition.Recognizer`); ``frame.image`` is
the (384, 640, 3) uint8 RGB camera image. An optional ``npu_latency_s(chip) -> float`` [s] puts
its results through the camera -> NPU timing pipeline, as ViTLR's are. Loading the file runs its code:
only load files you trust.
"""

from __future__ import annotations

from pathlib import Path

from tlsim.errors import TlsimError
from tlsim.userfile import load_factory


def load_recognizer(path: str, **kwargs):
    """The recognizer that ``make_recognizer(**kwargs)`` in the file at ``path`` returns.

    Raises:
        TlsimError: the file is missing, fails to import, lacks ``make_recognizer``, or returns
            something without ``reset`` and ``infer``.
    """
    file = Path(path)
    if not file.is_file():
        raise TlsimError(
            f"recognizer file {path} does not exist", "pass the path to a .py file defining make_recognizer()"
        )
    factory = load_factory(file, "recognizer", "make_recognizer")
    try:
        recognizer = factory(**kwargs)
    except TlsimError:
        raise
    except Exception as err:
        raise TlsimError(
            f"make_recognizer() in {path} failed: {type(err).__name__}: {err}",
            "fix the recognizer file or its arguments",
        ) from None
    for attr in ("reset", "infer"):
        if not callable(getattr(recognizer, attr, None)):
            raise TlsimError(
                f"recognizer from {path} has no {attr}() method", "implement the Recognizer interface (reset, infer)"
            )
    if not isinstance(getattr(recognizer, "name", None), str):
        recognizer.name = file.stem
    return recognizer
