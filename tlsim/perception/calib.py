"""Deprecated: ``python -m tlsim.perception.calib`` is ``python -m tlsim.vitlr.calib`` (the old path goes in v0.3)."""

from __future__ import annotations

import sys

from tlsim.vitlr import calib as _new

MESSAGE = "tlsim.perception.calib is deprecated: use python -m tlsim.vitlr.calib (the old path goes in v0.3)"


def main(argv: list[str] | None = None) -> int:
    print(MESSAGE, file=sys.stderr)
    return _new.main(argv)


if __name__ == "__main__":
    sys.exit(main())
