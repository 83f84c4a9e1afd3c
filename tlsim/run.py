"""``python -m tlsim.run --scene cross4``: one closed-loop episode, scored, with video and plots.

The ego camera feed goes through the recognizer and the HD-map ego-lane selector; the agent
drives; the judge scores red-light and amber violations, correct stops, false stops, hard
braking, collisions and route completion. Outputs in ``--out``: ``report.json``,
``episode.mp4`` (camera with detections, projected map points and threshold circles, selected vs
true state, and a top-down panel) and ``profile.png`` (speed against distance to the stop line,
over the signal-state timeline).

Perceptions: none, truth, noisy (no camera); gt-boxes, vitlr1, vitlr3, vitlr5 (camera), or a path to
a recognizer .py exposing make_recognizer(**kw). Loading an agent or a recognizer by path
(``--agent my_agent.py``, ``--perception my_recognizer.py``) runs that file's code: only load files
you trust.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Optional

import yaml

from tlsim.errors import ConfigError, TlsimError
from tlsim.loop import EpisodeSpec, NpuSettings, Outputs, build, record
from tlsim.loop.names import BACKENDS, PERCEPTIONS, VITLR_MODELS, canonical_perception, uses_camera
from tlsim.loop.workers import WORKER_THREADS, RecognizerRecipe, RemoteRecognizer
from tlsim.render.presets import PRESETS


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m tlsim.run", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--scene",
        default="cross4",
        help="scene name (`python -m tlsim.scenes list`), scene folder, .sumocfg, .net.xml, "
        "game:NAME.sumocfg or netgenerate:grid3",
    )
    parser.add_argument(
        "--agent",
        default="stop_line",
        help="agent name in agents/ (stop_line, oracle, ignore_lights, ppo) or a path to an agent .py (runs its code)",
    )
    parser.add_argument(
        "--perception",
        default="vitlr3",
        metavar="NAME",
        help=f"one of {', '.join(PERCEPTIONS)} (default vitlr3: the committed ViTLR-3), or a path to a "
        "recognizer .py exposing make_recognizer(**kw) (runs its code)",
    )
    parser.add_argument(
        "--perception-arg",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="keyword argument of a recognizer file's make_recognizer (repeatable; VALUE is YAML)",
    )
    parser.add_argument(
        "--backend",
        default="rknn",
        choices=BACKENDS,
        help="ViTLR runtime: rknn (INT8 in rknn-toolkit2's simulator, built at start-up, ~1 min; the "
        "reference), int8 (the same INT8 graph in onnxruntime, fast), onnx (float, fast) or torch",
    )
    parser.add_argument(
        "--models",
        default=None,
        metavar="DIR",
        help="folder holding the ViTLR model folders vitlr1/3/5 (default: the repository's models/)",
    )
    parser.add_argument(
        "--noise-params",
        default=None,
        metavar="JSON",
        help="parameters of the noisy perception model (default: the shipped fit)",
    )
    _add_npu_arguments(parser)
    parser.add_argument(
        "--conditions",
        default=None,
        help=f"preset ({', '.join(PRESETS)}) or a YAML file of conditions; default: the scene's",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed for SUMO, rendering, noise and localization")
    parser.add_argument(
        "--duration", type=float, default=None, metavar="S", help="seconds after the ego departs (default: the scene's)"
    )
    parser.add_argument("--out", default="out/run", help="output folder for report.json, episode.mp4, profile.png")
    parser.add_argument("--renderer", default="auto", choices=["auto", "egl", "tiny"])
    parser.add_argument("--no-video", action="store_true", help="skip episode.mp4 (faster)")
    _add_camera_arguments(parser)
    parser.add_argument(
        "--sequential",
        action="store_true",
        help="render and recognise in this process, one stage after the other (default: in worker "
        "processes that overlap with the simulation; the same result)",
    )
    return parser


def _add_camera_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--cameras",
        default=None,
        metavar="RIG",
        help="wide (the one 40 deg camera), rig (wide + 16 deg telephoto; the HD map picks one per "
        "frame), or a list such as wide,tele (default: the scene's cameras, else wide)",
    )
    parser.add_argument(
        "--camera-mode",
        default="select",
        choices=["select", "both"],
        help="with a rig: select (the HD map picks one camera per frame, default) or both (ViTLR on "
        "every camera, one reading kept per frame; the NPU must keep up with all the streams)",
    )


def _add_npu_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--npu",
        default="rv1126",
        choices=["rv1126", "rv1126b"],
        help="chip whose estimated NPU latency delays ViTLR results (default rv1126)",
    )
    parser.add_argument(
        "--npu-policy",
        default="drop",
        choices=["drop", "queue"],
        help="frames arriving while the NPU is busy: drop (default) or queue",
    )
    parser.add_argument(
        "--npu-latency", type=float, default=None, metavar="S", help="override the estimated NPU latency per frame [s]"
    )


def _key_values(items: list[str], option: str) -> dict:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise ConfigError(f"{option} {item!r} is not KEY=VALUE", f"write {option} name=value")
        out[key] = yaml.safe_load(value)
    return out


def spec_from_args(args: argparse.Namespace) -> EpisodeSpec:
    """The episode the command line asks for (old perception names print a deprecation line)."""
    if args.duration is not None and not args.duration > 0:
        raise TlsimError(f"--duration {args.duration} is not positive", "pass a duration in seconds > 0")
    perception = canonical_perception(args.perception, "cli", "--perception")
    return EpisodeSpec(
        scene=args.scene,
        agent=args.agent,
        perception=perception,
        perception_args=_key_values(args.perception_arg, "--perception-arg"),
        backend=args.backend,
        models_dir=args.models,
        noise_params=args.noise_params,
        conditions=args.conditions,
        seed=args.seed,
        duration_s=args.duration,
        renderer=args.renderer,
        npu=NpuSettings(chip=args.npu, policy=args.npu_policy, latency_s=args.npu_latency),
        pipeline="off" if args.sequential else "auto",
        cameras=args.cameras,
        camera_mode=args.camera_mode,
        outputs=Outputs(folder=args.out, video=not args.no_video, progress_bar=True),
    )


def _distance_rows(report: dict) -> list[tuple]:
    bins = (report.get("selector") or {}).get("by_distance") or {}
    cells = ["-" if b["accuracy"] is None else f"{b['accuracy']:.2f}" for b in bins.values()]
    return [(f"selector by distance ({'/'.join(bins)} m)", " / ".join(cells))] if bins else []


def _rig_rows(report: dict) -> list[tuple]:
    rig = report.get("rig")
    if not rig:
        return []
    frames = ", ".join(f"{k} {v}" for k, v in rig["frames_by_camera"].items())
    if rig.get("mode") == "both":
        return [("readings kept", f"{frames} (NPU {rig['npu_fps']} frames/s)")]
    npu = f", NPU {rig['npu_fps']} frames/s" if rig.get("npu_fps") else ""
    return [("camera frames", f"{frames} ({rig['switches']} switches{npu})")]


def summary_table(report: dict) -> str:
    rows = [
        ("score", f"{report['score']:.3f}"),
        ("red violations", report["red_violations"]),
        ("amber violations", report["amber_violations"]),
        ("stopped correctly", report["stopped_correctly"]),
        ("false stops", report["false_stops"]),
        ("hard brakes", report["hard_brakes"]),
        ("collisions", report["collisions"]),
        ("route completion", f"{report['route_completion']:.2f}"),
        ("selector accuracy", "-" if report["selector_accuracy"] is None else f"{report['selector_accuracy']:.3f}"),
        ("false-go frames", report["false_go_frames"]),
        ("green-start delay", _seconds(report["green_start_delay_median_s"])),
        *_distance_rows(report),
        *_rig_rows(report),
        ("simulated s", f"{report['sim_s']:.1f}"),
        ("wall s", f"{report['wall_s']:.1f}"),
        ("real-time factor", f"{report['realtime_factor']:.2f}"),
    ]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def _seconds(value: Optional[float]) -> str:
    return "-" if value is None else f"{value:.2f} s (median)"


def run(args: argparse.Namespace) -> tuple[dict, Optional[str]]:
    """Parse -> spec -> build -> record; returns the report and the int8 comparison line (or ``None``)."""
    spec = spec_from_args(args)
    loop = build(spec, progress=lambda m: print(m, file=sys.stderr, flush=True))
    try:
        _, report = record(loop, spec)
        line = int8_comparison(loop, spec) if spec.backend == "rknn" else None  # the product's default
    finally:
        loop.close()  # the worker processes stop with the episode, however it ends
    return report, line


def int8_comparison(loop, spec: EpisodeSpec, repeats: int = 8) -> Optional[str]:
    """How much faster ``--backend int8`` reads a frame than the episode's backend (the rknn simulator) did.

    The episode's figure is its recognizer's mean wall time per frame; the int8 one is measured
    now, on the episode's last frame, with the same CPU threads. ``None`` unless the episode ran a
    built-in ViTLR model on another backend than ``int8``.
    """
    recognizer = getattr(loop.sensing, "recognizer", None)
    frames = getattr(recognizer, "frames_recognized", 0)
    if spec.backend == "int8" or spec.perception not in VITLR_MODELS or not frames:
        return None
    frame = loop.last_frame
    if frame is None:
        return None
    threads = WORKER_THREADS if isinstance(recognizer, RemoteRecognizer) else None
    try:
        int8 = replace(RecognizerRecipe.from_spec(spec, threads), backend="int8").make()
        for _ in range(2):  # onnxruntime's first calls allocate
            int8.infer(frame)
        t0 = time.perf_counter()
        for _ in range(repeats):
            int8.infer(frame)
        int8_ms = 1e3 * (time.perf_counter() - t0) / repeats
    except TlsimError as err:
        return f"--backend int8 is not available for {spec.perception}: {err}"
    ms = 1e3 * recognizer.recognize_busy_s / frames
    return (
        f"--backend int8 (the same INT8 graph in onnxruntime) reads a frame in {int8_ms:.0f} ms, "
        f"{spec.backend} took {ms:.0f} ms: {ms / int8_ms:.1f}x faster"
    )


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        report, int8_line = run(args)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    print(f"scene {report['scene']}  seed {report['seed']}  agent {report['agent']}  perception {report['perception']}")
    print(summary_table(report))
    for ev in report["events"]:
        if ev["kind"] != "crossed":
            link = ev.get("link_index") if ev.get("link_index") is not None else ""
            print(f"  t={ev['t_s']:7.2f}s  {ev['kind']:<17s} {ev.get('tls_id') or ''}:{link} {ev.get('state') or ''}")
    video = not args.no_video and uses_camera(report["perception"])
    if int8_line:
        print(int8_line)
    print(f"wrote {Path(args.out) / 'report.json'}, profile.png" + (", episode.mp4" if video else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
