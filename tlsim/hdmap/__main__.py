"""``python -m tlsim.hdmap show --scene NAME_OR_PATH --out map.png``: draw a scene's HD map."""

from __future__ import annotations

import argparse
import sys

from tlsim.errors import TlsimError
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.show import draw_map
from tlsim.scenes import load_scene


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tlsim.hdmap", description=__doc__)
    sub = parser.add_subparsers(dest="cmd", required=True)
    show = sub.add_parser("show", help="draw lanes, stop lines, heads and lane-to-head associations")
    show.add_argument("--scene", required=True, help="scene name, scene folder, .sumocfg or .net.xml")
    show.add_argument("--out", required=True, help="PNG file to write")
    show.add_argument(
        "--focus",
        type=float,
        default=None,
        metavar="M",
        help="crop to this half-size [m] around the first signalized junction",
    )
    info = sub.add_parser("info", help="print the signal groups and heads")
    info.add_argument("--scene", required=True)
    args = parser.parse_args(argv)
    try:
        hdmap = HDMap.from_scene(load_scene(args.scene))
        if args.cmd == "show":
            out = draw_map(hdmap, args.out, focus_m=args.focus)
            print(f"wrote {out}: {len(hdmap.tls_ids)} signals, {len(hdmap.links)} links, {len(hdmap.heads)} heads")
        else:
            for group in hdmap.groups.values():
                heads = ", ".join(
                    f"{h.placement}@({h.position[0]:.1f},{h.position[1]:.1f},{h.position[2]:.1f})"
                    for h in hdmap.heads_of_group(group.id)
                )
                print(
                    f"{group.id}: links {list(group.link_indices)} lanes {list(group.lanes)} arrow={group.arrow}: {heads}"
                )
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
