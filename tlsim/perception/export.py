"""Deprecated: ``python -m tlsim.perception.export`` is ``python -m tlsim.deploy.export`` (the old path goes in v0.3)."""

from __future__ import annotations

import sys

from tlsim.deploy import export as _new

MESSAGE = "tlsim.perception.export is deprecated: use python -m tlsim.deploy.export (the old path goes in v0.3)"


def main(argv: list[str] | None = None) -> int:
    print(MESSAGE, file=sys.stderr)
    return _new.main(argv)


if __name__ == "__main__":
    sys.exit(main())
