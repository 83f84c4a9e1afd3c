"""``python -m tlsim.run --scene cross4``: one closed-loop episode, scored, with video and plots.

The ego camera feed goes through the recognizer and the HD-map ego-lane selector; the agent
drives; the judge scores red-light and amber violations, correct stops, false stops, hard
braking, collisions and route completion. Outputs in ``--out``: ``report.json``,
``episode.mp4`` (camera with detections, projected map points and threshold circles, selected vs
true state, and a top-down panel) and ``profile.png`` (speed against distance to the stop line,
over the signal-state timeline).

Loading an agent by path (``--agent my_agent.py``) runs that file's code: only load files you trust.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tlsim.errors import TlsimError


def build_parser() -> argparse.ArgumentParser:
    from tlsim.recognition.factory import BACKENDS, PERCEPTIONS
    from tlsim.render.presets import PRESETS

    parser = argparse.ArgumentParser(prog="python -m tlsim.run", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scene", default="cross4", help="scene name (`python -m tlsim.scenes list`), scene folder, .sumocfg or .net.xml")
    parser.add_argument("--agent", default="stop_line", help="agent name in agents/ (stop_line, oracle, ignore_lights, ppo) or a path to an agent .py (runs its code)")
    parser.add_argument("--perception", default="vitlr3", choices=PERCEPTIONS,
                        help="recognizer (default vitlr3: the committed ViTLR-3; oracle = ground-truth detections); "
                             "none = no camera, for agents that use the true state")
    parser.add_argument("--backend", default="rknn", choices=BACKENDS,
                        help="ViTLR runtime: rknn (INT8 in rknn-toolkit2's simulator, built at start-up, ~1 min), "
                             "onnx (float, fast) or torch")
    parser.add_argument("--models", default=None, metavar="DIR",
                        help="folder holding the ViTLR model folders vitlr1/3/5 (default: the repository's models/)")
    parser.add_argument("--npu", default="rv1126", choices=["rv1126", "rv1126b"],
                        help="chip whose estimated NPU latency delays ViTLR results (default rv1126)")
    parser.add_argument("--npu-policy", default="drop", choices=["drop", "queue"],
                        help="frames arriving while the NPU is busy: drop (default) or queue")
    parser.add_argument("--npu-latency", type=float, default=None, metavar="S",
                        help="override the estimated NPU latency per frame [s]")
    parser.add_argument("--conditions", default=None, help=f"preset ({', '.join(PRESETS)}) or a YAML file of conditions; default: the scene's")
    parser.add_argument("--seed", type=int, default=0, help="seed for SUMO, rendering, noise and localization")
    parser.add_argument("--duration", type=float, default=None, metavar="S", help="seconds after the ego departs (default: the scene's)")
    parser.add_argument("--out", default="out/run", help="output folder for report.json, episode.mp4, profile.png")
    parser.add_argument("--renderer", default="auto", choices=["auto", "egl", "tiny"])
    parser.add_argument("--no-video", action="store_true", help="skip episode.mp4 (faster)")
    return parser


def summary_table(report: dict) -> str:
    rows = [("score", f"{report['score']:.3f}"), ("red violations", report["red_violations"]),
            ("amber violations", report["amber_violations"]), ("stopped correctly", report["stopped_correctly"]),
            ("false stops", report["false_stops"]), ("hard brakes", report["hard_brakes"]), ("collisions", report["collisions"]),
            ("route completion", f"{report['route_completion']:.2f}"),
            ("selector accuracy", "-" if report["selector_accuracy"] is None else f"{report['selector_accuracy']:.3f}"),
            ("simulated s", f"{report['sim_s']:.1f}"), ("wall s", f"{report['wall_s']:.1f}"),
            ("real-time factor", f"{report['realtime_factor']:.2f}")]
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def run(args) -> dict:
    import cv2
    import numpy as np

    from tlsim.fsutil import atomic_write_text
    from tlsim.hdmap.map import HDMap
    from tlsim.loop import ClosedLoop
    from tlsim.planning import load_agent
    from tlsim.recognition.factory import make_recognizer
    from tlsim.recognition.pipeline import PipelineConfig
    from tlsim.render.presets import load_conditions
    from tlsim.scenes import load_scene
    from tlsim.viz.overlay import PANEL_W, VideoWriter, camera_overlay, topdown_panel
    from tlsim.viz.profile import plot_profile

    if args.duration is not None and not args.duration > 0:
        raise TlsimError(f"--duration {args.duration} is not positive", "pass a duration in seconds > 0")
    scene = load_scene(args.scene)
    hdmap = HDMap.from_scene(scene)
    agent = load_agent(args.agent)
    from tlsim.recognition.factory import MODELS_DIR

    recognizer = make_recognizer(args.perception, args.backend, models_dir=Path(args.models) if args.models else MODELS_DIR,
                                 progress=lambda m: print(m, file=sys.stderr, flush=True))
    pipeline = None
    if callable(getattr(recognizer, "npu_latency_s", None)):
        pipeline = PipelineConfig(npu_latency_s=args.npu_latency, chip=args.npu, policy=args.npu_policy)
    loop = ClosedLoop(scene, hdmap, agent, recognizer, seed=args.seed, duration_s=args.duration, renderer=args.renderer,
                      pipeline=pipeline)
    if args.conditions:
        heading = hdmap.lanes[loop.ego_spec.start_lane].heading_at_end()
        loop.conditions = load_conditions(args.conditions, scene.spec.conditions, heading)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    video = None if (args.no_video or recognizer is None) else VideoWriter(str(out / "episode.mp4"), 15.0, (640 + PANEL_W, 384))
    try:
        from tqdm import tqdm
        bar = tqdm(total=round(loop.duration_s, 1), unit="sim s", file=sys.stderr, leave=False, mininterval=1.0,
                   disable=None, bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} sim s [{elapsed}<{remaining}]")
    except ImportError:  # pragma: no cover
        bar = None
    state = {"t0": None}

    def progress(rec):
        if state["t0"] is None:
            state["t0"] = rec.t_s
        if bar is not None:
            target = min(round(rec.t_s - state["t0"], 1), bar.total)
            bar.update(target - bar.n)
        if video is not None:
            cam = camera_overlay(rec.frame.image, rec)
            panel = topdown_panel(hdmap, rec, rec.vehicles, rec.tls_states, cam.shape[0])
            video.write(np.hstack([cam, panel]))

    try:
        result = loop.run(progress)
    finally:
        if bar is not None:
            bar.close()
        if video is not None:
            video.close()
    s = result.summary
    report = {
        "scene": scene.name, "seed": args.seed, "agent": result.agent, "perception": args.perception,
        "backend": args.backend if args.perception != "oracle" else None, "conditions": args.conditions or "scene",
        "score": s["score"], "red_violations": s["red_violations"], "amber_violations": s["amber_violations"],
        "stopped_correctly": s["stopped_correctly"], "false_stops": s["false_stops"], "collisions": s["collisions"],
        "hard_brakes": s["hard_brakes"], "route_completion": s["route_completion"],
        "selector_accuracy": result.selector["accuracy"], "selector": result.selector,
        "sim_s": round(result.sim_s, 3), "wall_s": round(result.wall_s, 3),
        "realtime_factor": round(result.sim_s / max(result.wall_s, 1e-9), 3),
        "timings_s": {k: round(v, 3) for k, v in result.timings.items()},
        "ego_route": loop.route, "events": s["events"],
    }
    if loop.pipeline is not None:
        report["npu"] = {"chip": args.npu, "policy": args.npu_policy, "latency_s": round(loop.pipeline.latency_s, 4),
                         "capture_delay_s": loop.pipeline.config.capture_delay_s,
                         "frames_processed": loop.pipeline.processed, "frames_dropped": loop.pipeline.dropped}
    atomic_write_text(out / "report.json", json.dumps(report, indent=1))
    plot_profile(result.records, str(out / "profile.png"), f"{scene.name} seed {args.seed} agent {result.agent} perception {args.perception}")
    return report


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        report = run(args)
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
            print(f"  t={ev['t_s']:7.2f}s  {ev['kind']:<17s} {ev.get('tls_id') or ''}:{ev.get('link_index') if ev.get('link_index') is not None else ''} {ev.get('state') or ''}")
    print(f"wrote {Path(args.out) / 'report.json'}, profile.png" + ("" if args.no_video or args.perception == "none" else ", episode.mp4"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
