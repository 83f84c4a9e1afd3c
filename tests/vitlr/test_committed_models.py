"""The committed ViTLR models are honest: they load, and their card's figures reproduce.

Each ``models/vitlr<n>[_camera]/metrics.json`` names a few test clips of the dataset seed (and
the cameras they were rendered with); this test renders them again from the seed alone (no
dataset needed) and re-evaluates the model. The figures must match the card within 2 points.

Every model's folder is checked in ``make test``; the card's figures are re-measured there for the
released ViTLR-3 and in ``make suite`` (the ``slow`` tests) for the others: the telephoto
specialist (whose reads ``make test`` checks in closed loop, tests/loop/test_rig_sensing.py) and
the models no suite case or default runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tlsim.vitlr.card import reproduce_subset
from tlsim.vitlr.model import load_model_dir

MODELS = Path(__file__).resolve().parents[2] / "models"
NAMES = ("vitlr1", "vitlr3", "vitlr5", "vitlr3_tele")
#: Re-measured in ``make test``.
FAST = ("vitlr3",)


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    # One folder for all models: they share the subset clips, rendered once.
    return tmp_path_factory.mktemp("subset")


@pytest.mark.parametrize("name", NAMES)
def test_committed_model_loads_and_has_its_card(name):
    folder = MODELS / name
    model, _meta = load_model_dir(folder)
    assert model.cfg.frames == int(name[5])
    assert (folder / "weights.pt").stat().st_size < 20 * 2**20
    card = (folder / "card.md").read_text(encoding="utf-8")
    assert "python -m tlsim.vitlr.train" in card
    metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    for key in ("map50", "precision", "recall", "f1", "by_distance", "by_scenario", "n_frames", "n_images", "subset"):
        assert key in metrics


@pytest.mark.parametrize("name", [n if n in FAST else pytest.param(n, marks=pytest.mark.slow) for n in NAMES])
def test_committed_model_reproduces_its_card(name, regenerated):
    folder = MODELS / name
    card_figs, now = reproduce_subset(folder, regenerated)
    assert now["n_images"] == len(card_figs["clips"]) * card_figs["frames_per_clip"]
    for key in ("map50", "f1"):
        assert abs(now[key] - card_figs[key]) <= 0.02, (key, now[key], card_figs[key])
