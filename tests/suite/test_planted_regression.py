"""A selector that always says green must make the suite fail, naming the case that now runs the red."""

from tlsim.selector import ego_lane
from tlsim.signals import SignalState
from tlsim.suite.__main__ import main
from tlsim.suite.runner import DEFAULT_CASES

BASELINE = DEFAULT_CASES / "baseline.json"


def test_always_green_selector_is_a_regression(monkeypatch, tmp_path, capsys):
    real = ego_lane.EgoLaneSelector.select

    def always_green(self, *args, **kwargs):
        out = real(self, *args, **kwargs)
        return ego_lane.SelectorOutput(SignalState.GREEN, 1.0, 0.0, SignalState.GREEN, out.chosen, out.projections)

    # Patched in this process, so the case runs inline (spawned workers would import the real selector).
    # The case is the left turn on its red arrow with no queue ahead: nothing but the signal stops the ego.
    monkeypatch.setattr(ego_lane.EgoLaneSelector, "select", always_green)
    code = main(
        [
            "--backend",
            "inline",
            "--filter",
            "name:cross4_arrow_red_turning_ego",
            "--baseline",
            str(BASELINE),
            "--out",
            str(tmp_path / "out"),
            "--no-video",
        ]
    )
    stdout = capsys.readouterr().out
    assert code == 1, stdout
    lines = [ln for ln in stdout.splitlines() if ln.startswith("REGRESSION ")]
    assert any("cross4_arrow_red_turning_ego" in ln for ln in lines), stdout
    assert all(len(ln) < 400 for ln in lines)
