"""``python -m tlsim.run --scene cross4``: run one headless episode and print what the ego met.

At this stage the ego drives its route with the ground-truth signal states; the
report lists the ego's next signal over time and the signals it passed.
"""

from __future__ import annotations

import argparse
import json
import sys

from tlsim.errors import TlsimError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m tlsim.run", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", default="cross4", help="scene name (see `python -m tlsim.scenes list`), scene folder, .sumocfg or .net.xml")
    parser.add_argument("--seed", type=int, default=0, help="seed for SUMO and every random choice (default 0)")
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="seconds to simulate after the ego departs (default: the scene's)")
    parser.add_argument("--step-length", type=float, default=None, metavar="S", help="simulation step [s] (default 1/15)")
    parser.add_argument("--json", default=None, metavar="PATH", help="also write the summary as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from tlsim.episode import format_summary, run_episode
    from tlsim.fsutil import atomic_write_text
    from tlsim.scenes import load_scene

    try:
        if args.duration is not None and not args.duration > 0:
            raise TlsimError(f"--duration {args.duration} is not positive", "pass a duration in seconds > 0")
        if args.step_length is not None and not 0.001 <= args.step_length <= 1.0:
            raise TlsimError(f"--step-length {args.step_length} is outside 0.001..1 s", "pass a step length such as 0.0667")
        summary = run_episode(load_scene(args.scene), seed=args.seed, duration_s=args.duration, step_length_s=args.step_length)
        print(format_summary(summary))
        if args.json:
            atomic_write_text(args.json, json.dumps(summary.to_dict(), indent=1))
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
