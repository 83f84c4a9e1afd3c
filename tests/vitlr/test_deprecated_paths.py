"""The ``python -m tlsim.perception.*`` entry points of v0.1 still work, and say where they went."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

NEW = {
    "train": "tlsim.vitlr.train",
    "evaluate": "tlsim.deploy.evaluate",
    "export": "tlsim.deploy.export",
    "calib": "tlsim.vitlr.calib",
    "card": "tlsim.vitlr.card",
}


@pytest.mark.parametrize("name", sorted(NEW))
def test_old_entry_point_warns_once_and_runs_the_new_main(name, capsys):
    shim = importlib.import_module(f"tlsim.perception.{name}")
    with pytest.raises(SystemExit) as exc:
        shim.main(["--help"])
    assert exc.value.code == 0
    out, err = capsys.readouterr()
    assert err.splitlines() == [shim.MESSAGE]
    assert shim.MESSAGE.startswith(f"tlsim.perception.{name} is deprecated: use python -m ")
    assert shim.MESSAGE.endswith("(the old path goes in v0.3)")
    assert f"usage: python -m {NEW[name]}" in out


def test_old_entry_point_passes_the_exit_status_on(tmp_path, capsys):
    from tlsim.perception import calib

    assert calib.main(["--data", str(tmp_path / "missing"), "--out", str(tmp_path / "calib")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0] == calib.MESSAGE and err[1].startswith("error: ")


def test_old_module_path_runs_as_a_program():
    proc = subprocess.run([sys.executable, "-m", "tlsim.perception.evaluate", "--help"], capture_output=True, text=True)
    assert proc.returncode == 0
    assert proc.stderr.splitlines()[0].startswith(
        "tlsim.perception.evaluate is deprecated: use python -m tlsim.vitlr.evaluate"
    )
    assert "--backend {torch,onnx,rknn}" in proc.stdout
