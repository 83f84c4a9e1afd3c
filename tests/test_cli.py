"""The CLIs print one line naming the problem and the fix, never a traceback."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

from tlsim.scenes import scenes_dir


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd, timeout=1800)


def assert_one_line_error(proc, *fragments):
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("error: ") and "fix:" in lines[0]
    for frag in fragments:
        assert frag in lines[0]


def test_missing_scene():
    assert_one_line_error(run("tlsim.run", "--scene", "atlantis"), "atlantis", "cross4")


def test_missing_scene_path(tmp_path):
    assert_one_line_error(run("tlsim.run", "--scene", str(tmp_path / "nope.net.xml")), "nope.net.xml")


def test_signal_free_network(signal_free_net):
    assert_one_line_error(run("tlsim.run", "--scene", str(signal_free_net)), "no traffic lights")


def test_unknown_key_in_scene_yaml(tmp_path):
    dst = tmp_path / "cross4"
    shutil.copytree(scenes_dir() / "cross4", dst)
    data = yaml.safe_load((dst / "scene.yaml").read_text())
    data["conditons"] = {}
    (dst / "scene.yaml").write_text(yaml.safe_dump(data))
    assert_one_line_error(run("tlsim.run", "--scene", str(dst)), "conditons", "scene.yaml", "conditions")


def test_malformed_yaml(tmp_path):
    dst = tmp_path / "cross4"
    shutil.copytree(scenes_dir() / "cross4", dst)
    (dst / "scene.yaml").write_text("name: cross4\nnetwork: [net: x\n")
    assert_one_line_error(run("tlsim.run", "--scene", str(dst)), "malformed YAML")


def test_malformed_net_xml(tmp_path):
    bad = tmp_path / "bad.net.xml"
    bad.write_text('<net version="1.20"><edge id="a"></net>')
    assert_one_line_error(run("tlsim.run", "--scene", str(bad)), "malformed XML", "line 1")
    assert_one_line_error(
        run("tlsim.hdmap", "show", "--scene", str(bad), "--out", str(tmp_path / "m.png")), "malformed XML"
    )


def test_malformed_plain_xml_build_keeps_network(tmp_path):
    dst = tmp_path / "cross4"
    shutil.copytree(scenes_dir() / "cross4", dst)
    before = (dst / "cross4.net.xml").read_bytes()
    (dst / "cross4.edg.xml").write_text("<edges><edge id='x' from='N'")
    assert_one_line_error(run("tlsim.scenes", "build", str(dst)), "netconvert failed")
    assert (dst / "cross4.net.xml").read_bytes() == before  # the failed build lost nothing
    assert sorted(p.name for p in dst.iterdir() if p.name.startswith(".")) == []


def test_bad_duration():
    assert_one_line_error(run("tlsim.run", "--duration", "-3"), "--duration")


def test_run_cross4_writes_report_video_and_profile(tmp_path):
    # The float backend: the same closed loop on the INT8 rknn simulator (the demo's default) is
    # the suite's vitlr3_rknn_cross4_red_arrival case, which would double this test's time
    # (tests/deploy runs the real rknn-toolkit2 build and simulator).
    out = tmp_path / "run"
    proc = run(
        "tlsim.run", "--scene", "cross4", "--seed", "0", "--duration", "30", "--backend", "onnx", "--out", str(out)
    )
    assert proc.returncode == 0, proc.stderr
    assert "score" in proc.stdout and "real-time factor" in proc.stdout
    report = json.loads((out / "report.json").read_text())
    for key in (
        "scene",
        "seed",
        "agent",
        "perception",
        "backend",
        "score",
        "red_violations",
        "amber_violations",
        "stopped_correctly",
        "false_stops",
        "collisions",
        "hard_brakes",
        "route_completion",
        "selector_accuracy",
        "sim_s",
        "wall_s",
        "events",
    ):
        assert key in report
    assert report["red_violations"] == 0 and report["stopped_correctly"] == 1
    assert report["perception"] == "vitlr3" and report["backend"] == "onnx"
    assert report["selector_accuracy"] > 0.7
    import cv2

    cap = cv2.VideoCapture(str(out / "episode.mp4"))
    assert cap.get(cv2.CAP_PROP_FRAME_COUNT) >= 400
    ok, frame = cap.read()
    assert ok and frame.shape == (384, 900, 3)
    assert (out / "profile.png").read_bytes()[:4] == b"\x89PNG"


def test_run_same_seed_same_result(tmp_path):
    reports = []
    for name in ("a", "b"):
        out = tmp_path / name
        proc = run("tlsim.run", "--agent", "oracle", "--perception", "none", "--seed", "3", "--out", str(out))
        assert proc.returncode == 0, proc.stderr
        reports.append(json.loads((out / "report.json").read_text()))
    for r in reports:
        r.pop("wall_s"), r.pop("realtime_factor"), r.pop("timings_s")
    assert reports[0] == reports[1]


def test_run_takes_any_non_negative_seed(tmp_path):
    for seed in (2**31, 2**32 - 1, 2**63):
        out = tmp_path / str(seed)
        args = ("--perception", "truth", "--duration", "3", "--no-video", "--out", str(out))
        proc = run("tlsim.run", "--seed", str(seed), *args)
        assert proc.returncode == 0, proc.stderr
        assert json.loads((out / "report.json").read_text())["seed"] == seed
    assert_one_line_error(run("tlsim.run", "--seed", "-1", "--perception", "truth"), "seed -1", "non-negative")


def test_unknown_agent_and_bad_agent_file(tmp_path):
    assert_one_line_error(run("tlsim.run", "--agent", "nosuch"), "nosuch", "stop_line")
    bad = tmp_path / "bad_agent.py"
    bad.write_text(
        "def make_agent():\n    class A:\n        def reset(self): pass\n        def act(self, obs): return float('nan')\n    return A()\n"
    )
    assert_one_line_error(run("tlsim.run", "--agent", str(bad), "--perception", "none"), "non-finite")


def test_vitlr_without_weights_is_a_clear_error(tmp_path):
    assert_one_line_error(run("tlsim.run", "--perception", "vitlr3", "--models", str(tmp_path)), "vitlr3")


def test_corrupt_vitlr_weights_are_a_clear_error(tmp_path):
    import shutil

    from tlsim.recognition.factory import MODELS_DIR

    dst = tmp_path / "vitlr3"
    dst.mkdir()
    shutil.copyfile(MODELS_DIR / "vitlr3" / "config.json", dst / "config.json")
    dst.joinpath("weights.pt").write_bytes((MODELS_DIR / "vitlr3" / "weights.pt").read_bytes()[:1000])
    assert_one_line_error(
        run("tlsim.run", "--perception", "vitlr3", "--backend", "onnx", "--models", str(tmp_path)),
        "weights.pt",
        "re-export",
    )


def test_run_any_network_by_path(netgenerate_grid, tmp_path):
    import os

    env = dict(os.environ, TLSIM_CACHE=str(tmp_path))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "tlsim.run",
            "--scene",
            str(netgenerate_grid),
            "--duration",
            "20",
            "--agent",
            "oracle",
            "--perception",
            "none",
            "--out",
            str(tmp_path / "grid"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=1800,
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "grid" / "report.json").read_text())["collisions"] == 0


def test_hdmap_show_cli(tmp_path):
    out = tmp_path / "cross4.png"
    proc = run("tlsim.hdmap", "show", "--scene", "cross4", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_bench_traffic(tmp_path):
    out = tmp_path / "bench.json"
    proc = run("tlsim.bench", "traffic", "--steps", "200", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    result = json.loads(out.read_text())
    assert result["scene"] == "cross4"
    assert result["sumo_steps_per_s"] > 0 and result["vehicles_mean"] > 5


def test_demo_defaults_to_vitlr3_on_the_rknn_simulator():
    from tlsim.run import build_parser

    args = build_parser().parse_args([])
    assert (args.scene, args.perception, args.backend) == ("cross4", "vitlr3", "rknn")


def test_run_a_recognizer_by_path(tmp_path):
    plugin = Path(__file__).parent / "recognition" / "plugins" / "tiny_recognizer.py"
    out = tmp_path / "plugin"
    proc = run(
        "tlsim.run",
        "--perception",
        str(plugin),
        "--perception-arg",
        "score=0.7",
        "--duration",
        "15",  # the scene's ego starts 280 m out: the selector is scored from 120 m
        "--no-video",
        "--out",
        str(out),
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["perception"] == str(plugin) and report["backend"] is None
    assert report["selector_accuracy"] is not None and report["selector_accuracy"] > 0.8
    assert_one_line_error(
        run("tlsim.run", "--perception", str(tmp_path / "missing.py")), "missing.py", "make_recognizer"
    )
    assert_one_line_error(run("tlsim.run", "--perception", str(plugin), "--perception-arg", "score"), "KEY=VALUE")


def test_old_perception_name_is_an_alias(tmp_path):
    proc = run("tlsim.run", "--perception", "oracle", "--duration", "3", "--no-video", "--out", str(tmp_path / "old"))
    assert proc.returncode == 0, proc.stderr
    assert "perception 'oracle' (--perception) is deprecated, use 'gt-boxes'" in proc.stderr
    assert json.loads((tmp_path / "old" / "report.json").read_text())["perception"] == "gt-boxes"
    assert_one_line_error(run("tlsim.run", "--perception", "vitlr4"), "unknown perception 'vitlr4'", "gt-boxes")
