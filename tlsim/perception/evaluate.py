"""Deprecated: ``python -m tlsim.perception.evaluate`` is ``python -m tlsim.vitlr.evaluate``, and
``python -m tlsim.deploy.evaluate`` for ``--backend onnx`` or ``rknn`` (the old path goes in v0.3).

It runs :mod:`tlsim.deploy.evaluate`, which takes every option of the old module
(``--backend torch`` evaluates as :mod:`tlsim.vitlr.evaluate` does).
"""

from __future__ import annotations

import sys

from tlsim.deploy import evaluate as _new

MESSAGE = (
    "tlsim.perception.evaluate is deprecated: use python -m tlsim.vitlr.evaluate, or python -m "
    "tlsim.deploy.evaluate for --backend onnx or rknn (the old path goes in v0.3)"
)


def main(argv: list[str] | None = None) -> int:
    print(MESSAGE, file=sys.stderr)
    return _new.main(argv)


if __name__ == "__main__":
    sys.exit(main())
