"""The dependency set from DESIGN.md installs and imports together (rknn-toolkit2 with --no-deps)."""

import importlib.metadata as md


def test_pins():
    assert md.version("onnx") == "1.18.0"
    assert md.version("protobuf") == "4.25.8"
    assert md.version("torch").startswith("2.13.0")
    assert md.version("rknn-toolkit2") == "2.5.0"
    assert md.version("libsumo") == "1.28.0"
    assert int(md.version("setuptools").split(".")[0]) < 81


def test_imports():
    import cv2  # noqa: F401
    import gymnasium  # noqa: F401
    import highway_env  # noqa: F401
    import libsumo  # noqa: F401
    import pybullet  # noqa: F401
    from rknn.api import RKNN  # noqa: F401


def test_import_tlsim_does_no_work():
    import subprocess
    import sys

    code = "import sys, tlsim; print(any(m in sys.modules for m in ('libsumo', 'pybullet', 'torch', 'sumolib')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"


def test_one_importer_rule():
    """libsumo is imported only by tlsim.traffic, pybullet only by tlsim.render."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1] / "tlsim"
    for path in root.rglob("*.py"):
        text = path.read_text()
        rel = path.relative_to(root).as_posix()
        if re.search(r"^\s*(import|from)\s+libsumo\b", text, re.M):
            assert rel.startswith("traffic/"), rel
        if re.search(r"^\s*(import|from)\s+pybullet\b", text, re.M):
            assert rel.startswith("render/"), rel
