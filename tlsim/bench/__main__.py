"""``python -m tlsim.bench TARGET [--json PATH]``: run a benchmark, print and optionally save its figures."""

from __future__ import annotations

import argparse
import json
import sys

from tlsim.errors import TlsimError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tlsim.bench", description=__doc__)
    sub = parser.add_subparsers(dest="target", required=True)
    traffic = sub.add_parser("traffic", help="SUMO steps/s and vehicle count on a scene with traffic")
    traffic.add_argument("--scene", default="cross4")
    traffic.add_argument("--seed", type=int, default=0)
    traffic.add_argument("--steps", type=int, default=3000, help="timed steps per mode (default 3000)")
    traffic.add_argument("--json", default=None, metavar="PATH", help="write the figures as JSON")
    render = sub.add_parser("render", help="frames/s of render + ISP + ground truth on cross4 with traffic")
    render.add_argument("--frames", type=int, default=100)
    render.add_argument("--seed", type=int, default=0)
    render.add_argument("--json", default=None, metavar="PATH")
    loop = sub.add_parser("loop", help="real-time factor of the closed loop per backend, with the time split")
    loop.add_argument("--duration", type=float, default=30.0, help="simulated seconds per run")
    loop.add_argument("--seed", type=int, default=0)
    loop.add_argument("--json", default=None, metavar="PATH")
    envp = sub.add_parser("env", help="gym env steps/s (state/oracle and camera/vitlr)")
    envp.add_argument("--steps", type=int, default=2000)
    envp.add_argument("--seed", type=int, default=0)
    envp.add_argument("--json", default=None, metavar="PATH")
    args = parser.parse_args(argv)
    from tlsim.fsutil import atomic_write_text

    try:
        if args.target == "traffic":
            from tlsim.bench.traffic import bench_traffic

            result = bench_traffic(args.scene, seed=args.seed, steps=args.steps)
        elif args.target == "env":
            from tlsim.bench.env import bench_env

            result = bench_env(steps=args.steps, seed=args.seed)
        elif args.target == "loop":
            from tlsim.bench.loop import bench_loop

            result = bench_loop(duration_s=args.duration, seed=args.seed)
        elif args.target == "render":
            from tlsim.bench.render import bench_render

            result = bench_render(frames=args.frames, seed=args.seed)
        text = json.dumps(result, indent=1)
        print(text)
        if args.json:
            atomic_write_text(args.json, text + "\n")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
