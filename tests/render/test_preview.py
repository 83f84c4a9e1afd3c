import subprocess
import sys


def test_preview_sheet(tmp_path):
    out = tmp_path / "sheet.png"
    proc = subprocess.run(
        [sys.executable, "-m", "tlsim.render.preview", "--scene", "cross4", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert proc.returncode == 0, proc.stderr
    import cv2

    sheet = cv2.imread(str(out))
    assert sheet.shape == (3 * 384, 2 * 640, 3)
    assert "EGL" not in proc.stdout  # the plugin's chatter is silenced


def test_bench_render_cli(tmp_path):
    import json

    out = tmp_path / "render.json"
    proc = subprocess.run(
        [sys.executable, "-m", "tlsim.bench", "render", "--frames", "10", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert proc.returncode == 0, proc.stderr
    result = json.loads(out.read_text())
    assert result["width"] == 640 and result["height"] == 384 and result["frames_per_s"] > 0
    assert result["renderer"] in ("egl", "tiny")
