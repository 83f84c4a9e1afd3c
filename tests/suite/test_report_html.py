"""report.html opens in headless Chromium: no broken links, and the screenshot is not blank."""

import shutil
import subprocess

import numpy as np
import pytest

from tlsim.suite.report import broken_links

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


def test_report_html_has_no_broken_links(fast_run):
    out, _ = fast_run
    assert broken_links(out / "report.html") == []


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed (apt-get install chromium)")
def test_report_html_screenshot(fast_run, tmp_path):
    import cv2

    out, _ = fast_run
    report = out / "report.html"
    shot = tmp_path / "report.png"
    proc = subprocess.run(
        [
            CHROMIUM,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--allow-file-access-from-files",
            f"--user-data-dir={tmp_path / 'profile'}",
            "--window-size=1400,1800",
            "--virtual-time-budget=5000",
            f"--screenshot={shot}",
            report.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert shot.is_file(), proc.stderr[-2000:]
    img = cv2.imread(str(shot))
    assert img is not None and img.shape[0] >= 1000
    # Not blank: text, tables and thumbnails give many colours and contrast.
    assert img.std() > 20
    assert len(np.unique(img.reshape(-1, 3) // 16, axis=0)) > 50
    (out / "report_screenshot.png").write_bytes(shot.read_bytes())
