"""The CLIs print one line naming the problem and the fix, never a traceback."""

import json
import shutil
import subprocess
import sys

import pytest
import yaml

from tlsim.scenes import scenes_dir


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True, cwd=cwd, timeout=300)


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
    assert_one_line_error(run("tlsim.hdmap", "show", "--scene", str(bad), "--out", str(tmp_path / "m.png")), "malformed XML")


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


def test_run_cross4_stops_at_red_then_passes_on_green(tmp_path):
    out = tmp_path / "summary.json"
    proc = run("tlsim.run", "--scene", "cross4", "--seed", "0", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "next signal over time" in proc.stdout and "signals passed" in proc.stdout
    summary = json.loads(out.read_text())
    states = [ev["state"] for ev in summary["timeline"]]
    assert "RED" in states and states[-1] == "GREEN"
    assert [p["state"] for p in summary["passed"]] == ["GREEN"]
    assert min(v for *_, v in summary["trajectory"]) < 0.1  # it stopped for the red
    # determinism: the same seed gives the same trajectory
    again = tmp_path / "again.json"
    assert run("tlsim.run", "--scene", "cross4", "--seed", "0", "--json", str(again)).returncode == 0
    assert json.loads(again.read_text())["trajectory"] == summary["trajectory"]


def test_run_any_network_by_path(netgenerate_grid, tmp_path):
    import os

    env = dict(os.environ, TLSIM_CACHE=str(tmp_path))
    proc = subprocess.run([sys.executable, "-m", "tlsim.run", "--scene", str(netgenerate_grid), "--duration", "40"],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "next signal over time" in proc.stdout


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
