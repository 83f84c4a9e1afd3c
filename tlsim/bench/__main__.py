"""``python -m tlsim.bench TARGET [--json PATH]``: run a benchmark, print and optionally save its figures."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tlsim.bench.env import bench_env
from tlsim.bench.falsego import DEFAULT_SCENES, parse_seeds, sweep
from tlsim.bench.falsego import summary_lines as falsego_lines
from tlsim.bench.loop import DEFAULT_BACKENDS, bench_loop, parse_backends, summary_lines
from tlsim.bench.render import bench_render
from tlsim.bench.traffic import bench_traffic
from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text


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
    loop = sub.add_parser(
        "loop", help="real-time factor of the closed loop per backend, pipelined and sequential, with the time split"
    )
    loop.add_argument("--duration", type=float, default=30.0, help="simulated seconds per run")
    loop.add_argument("--seed", type=int, default=0)
    loop.add_argument(
        "--backends",
        default=",".join(DEFAULT_BACKENDS),
        metavar="LIST",
        help=f"comma-separated configurations (default {','.join(DEFAULT_BACKENDS)}; torch too)",
    )
    loop.add_argument("--profile", action="store_true", help="top functions per stage (cProfile, sequential loop)")
    loop.add_argument("--json", default=None, metavar="PATH")
    envp = sub.add_parser("env", help="gym env steps/s (state/truth, state/noisy and camera/vitlr3)")
    envp.add_argument("--steps", type=int, default=2000)
    envp.add_argument("--seed", type=int, default=0)
    envp.add_argument("--json", default=None, metavar="PATH")
    _add_perception_parser(sub)
    _add_falsego_parser(sub)
    _add_rig_parser(sub)
    _add_search_parser(sub)
    soak = sub.add_parser("soak", help="back-to-back env episodes in one process: RSS, fds, shm, children over time")
    soak.add_argument("--minutes", type=float, default=10.0)
    soak.add_argument("--perception", default="vitlr3", help="env perception (default vitlr3, camera mode)")
    soak.add_argument("--seed", type=int, default=0)
    soak.add_argument("--json", default=None, metavar="PATH")
    args = parser.parse_args(argv)
    try:
        if args.target == "traffic":
            result = bench_traffic(args.scene, seed=args.seed, steps=args.steps)
        elif args.target == "env":
            result = bench_env(steps=args.steps, seed=args.seed)
        elif args.target == "loop":
            result = bench_loop(
                duration_s=args.duration,
                seed=args.seed,
                backends=parse_backends(args.backends),
                profile=args.profile,
                progress=lambda line: print(line, file=sys.stderr, flush=True),
            )
            for line in summary_lines(result):
                print(line, file=sys.stderr)
        elif args.target == "perception":
            result = _run_perception(args)
        elif args.target == "falsego":
            result = _run_falsego(args)
        elif args.target == "rig":
            result = _run_rig(args)
        elif args.target == "search":
            result = _run_search(args)
        elif args.target == "soak":
            result = _run_soak(args)
        elif args.target == "render":
            result = bench_render(frames=args.frames, seed=args.seed)
        text = json.dumps(result, indent=1)
        print(text)
        if args.json:
            atomic_write_text(args.json, text + "\n")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


def _add_falsego_parser(sub) -> None:
    """``falsego``: reds, false goes and green-start delays of stop_line over seeded episodes."""
    fg = sub.add_parser(
        "falsego", help="false goes, reds and green-start delays of stop_line over many seeded episodes per model"
    )
    fg.add_argument("--models", default="vitlr1,vitlr3,vitlr5", help="ViTLR models, comma-separated")
    fg.add_argument("--seeds", default="0-49", help="episode seeds, e.g. 0-49 (default); seed s runs scene s %% N")
    fg.add_argument("--scenes", default=",".join(DEFAULT_SCENES), help="scenes, comma-separated")
    fg.add_argument("--backend", default="int8", help="ViTLR runtime (default int8, the fast INT8 one)")
    fg.add_argument("--duration", type=float, default=45.0, help="seconds per episode after the ego departs")
    fg.add_argument("--out", default="out/falsego", help="folder of the episodes and summary.json (resumes)")
    fg.add_argument("--json", default=None, metavar="PATH")


def _run_falsego(args) -> dict:
    result = sweep(
        Path(args.out),
        [m.strip() for m in args.models.split(",") if m.strip()],
        parse_seeds(args.seeds),
        tuple(s.strip() for s in args.scenes.split(",") if s.strip()),
        backend=args.backend,
        duration_s=args.duration,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
    )
    for line in falsego_lines(result):
        print(line, file=sys.stderr)
    # The events are in OUT/summary.json; stdout gets their count.
    return {
        **result,
        "models": {k: {**v, "false_go_events": len(v["false_go_events"])} for k, v in result["models"].items()},
    }


def _run_soak(args) -> dict:
    from tlsim.bench.soak import DEFAULT_CONFIG, bench_soak  # lazy: gymnasium and the env only for this target

    config = dict(DEFAULT_CONFIG)
    if args.perception != "vitlr3":
        config = {"perception": args.perception, "time_limit_s": DEFAULT_CONFIG["time_limit_s"]}
    progress = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731
    return bench_soak(args.minutes, config, args.seed, progress)


def _add_search_parser(sub) -> None:
    """``search``: TPE against random search on the planted weak stack (or any case and space)."""
    sp = sub.add_parser("search", help="TPE against random search: trials to the first violation, same budget")
    sp.add_argument("--case", default="tests/search/cases/cross4_weak_stack.yaml")
    sp.add_argument("--space", default="tests/search/cases/space_weak.yaml")
    sp.add_argument("--trials", type=int, default=30)
    sp.add_argument("--seeds", default="0-2", help="search seeds (default 0-2)")
    sp.add_argument("--workers", type=int, default=1)
    sp.add_argument("--out", default="out/bench_search", help="one search folder per sampler and seed (resumes)")
    sp.add_argument("--json", default=None, metavar="PATH")


def _run_search(args) -> dict:
    from tlsim.bench.search import bench_search  # lazy: Optuna loads only for this target

    return bench_search(
        args.case,
        args.space,
        args.trials,
        parse_seeds(args.seeds),
        out=args.out,
        workers=args.workers,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
    )


def _add_rig_parser(sub) -> None:
    """``rig``: the camera rig against the wide camera alone, accuracy by distance on the same episodes."""
    rp = sub.add_parser("rig", help="ego-lane accuracy by distance, camera rig against the wide camera, same episodes")
    rp.add_argument("--scenes", default="cross4,arterial", help="scenes, comma-separated (default cross4,arterial)")
    rp.add_argument("--seeds", default="0-3", help="episode seeds (default 0-3)")
    rp.add_argument("--cameras", default="wide,rig", help="settings to compare, semicolon- or comma-separated presets")
    rp.add_argument("--model", default="vitlr3")
    rp.add_argument("--backend", default="int8")
    rp.add_argument("--duration", type=float, default=45.0, help="seconds per episode after the ego departs")
    rp.add_argument("--depart-step", type=float, default=7.0, help="seed s departs s times this later [s]")
    rp.add_argument("--out", default="out/bench_rig", help="folder of the episodes and summary.json (resumes)")
    rp.add_argument("--json", default=None, metavar="PATH")


def _run_rig(args) -> dict:
    from tlsim.bench.rig import run_rig_bench  # lazy: only this target needs it
    from tlsim.bench.rig import summary_lines as rig_lines  # lazy: as above

    sep = ";" if ";" in args.cameras else ","
    result = run_rig_bench(
        Path(args.out),
        [s.strip() for s in args.scenes.split(",") if s.strip()],
        parse_seeds(args.seeds),
        [c.strip() for c in args.cameras.split(sep) if c.strip()],
        model=args.model,
        backend=args.backend,
        duration_s=args.duration,
        depart_step_s=args.depart_step,
        progress=lambda line: print(line, file=sys.stderr, flush=True),
    )
    for line in rig_lines(result):
        print(line, file=sys.stderr)
    return result


def _add_perception_parser(sub) -> None:
    """``perception``: ViTLR per backend, the NPU estimate, INT8 vs FP32 and the int8 emulation vs rknn."""
    perc = sub.add_parser(
        "perception",
        help="ViTLR per backend: wall ms/frame streaming, NPU estimate, INT8 vs FP32 mAP, int8 emulation vs rknn",
    )
    perc.add_argument("--models", default="models", help="folder holding vitlr1, vitlr3, vitlr5 (default models)")
    perc.add_argument(
        "--only", default="vitlr1,vitlr3,vitlr5", help="models to run, comma-separated (default all three)"
    )
    perc.add_argument("--data", default="data/stld", help="dataset whose --split gives the fixed frames")
    perc.add_argument(
        "--split", default="test", choices=("train", "val", "test"), help="split of the clips (default test)"
    )
    perc.add_argument("--clips", type=int, default=4, help="clips for the mAP and agreement figures (default 4)")
    perc.add_argument(
        "--backends", default="torch,onnx,rknn,int8", help="backends to run, comma-separated (default all four)"
    )
    perc.add_argument("--frames", type=int, default=30, help="frames timed per backend (default 30)")
    perc.add_argument("--threads", type=int, default=None, help="CPU threads of torch/onnxruntime (default: theirs)")
    perc.add_argument("--json", default=None, metavar="PATH")


def _run_perception(args) -> dict:
    # lazy: the perception bench loads torch, onnxruntime and rknn-toolkit2 (seconds); the others need none
    from tlsim.bench.perception import bench_perception

    return bench_perception(
        Path(args.models),
        args.data,
        args.clips,
        args.frames,
        args.threads,
        models=tuple(m.strip() for m in args.only.split(",") if m.strip()),
        split=args.split,
        backends=tuple(b.strip() for b in args.backends.split(",") if b.strip()),
    )


if __name__ == "__main__":
    sys.exit(main())
