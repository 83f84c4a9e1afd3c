"""``python -m tlsim.scenes {list,build NAME}``: list scenes, rebuild a scene's network."""

from __future__ import annotations

import argparse
import sys

from tlsim.errors import TlsimError
from tlsim.scenes import available_scenes, load_scene
from tlsim.scenes.build import build_scene


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tlsim.scenes", description=__doc__)
    sub = parser.add_subparsers(dest="cmd", required=True)
    sub.add_parser("list", help="list the named scenes")
    build = sub.add_parser("build", help="rebuild NAME's .net.xml from its plain XML with netconvert")
    build.add_argument("names", nargs="+", metavar="NAME")
    args = parser.parse_args(argv)
    try:
        if args.cmd == "list":
            for name in available_scenes():
                print(f"{name}: {load_scene(name).spec.description}")
        else:
            for name in args.names:
                print(f"built {build_scene(load_scene(name))}")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
