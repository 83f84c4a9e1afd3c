"""The dataset writer end to end on a tiny budget: labels schema, splits, card, resume, determinism."""

import json

import pytest

from tlsim.render.dataset import generate, plan_clip, render_one


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("stld")
    stats = generate(str(out), clips=3, frames=4, seed=11, workers=1)
    return out, stats


def test_layout_and_labels(tiny):
    out, stats = tiny
    splits = json.loads((out / "splits.json").read_text())
    ids = splits["train"] + splits["val"] + splits["test"]
    assert sorted(ids) == ["c00000", "c00001", "c00002"]
    for cid in ids:
        labels = json.loads((out / "clips" / cid / "labels.json").read_text())
        assert labels["fps"] == 15.0 and (labels["width"], labels["height"]) == (640, 384)
        assert set(labels["conditions"]) >= {"time_of_day_h", "night", "flicker", "glare", "overexposed", "weather"}
        assert len(labels["frames"]) == 4
        for fr in labels["frames"]:
            assert (out / "clips" / cid / fr["file"]).is_file()
            for light in fr["lights"]:
                assert set(light) >= {"head_id", "box", "state", "state6", "visibility", "distance_m", "occluded",
                                      "truncated", "blurred", "small", "flickered_dark", "relevant", "arrow"}
                assert light["state"] in ("red", "yellow", "green", "off")
    card = (out / "card.md").read_text()
    assert "Table I" in card and "| train |" in card
    assert sum(s["clips"] for s in stats.values()) == 3
    assert not list((out / "clips").glob(".*"))  # no temp folders left


def test_resume_skips_finished_clips(tiny):
    out, _ = tiny
    before = (out / "clips" / "c00001" / "labels.json").stat().st_mtime_ns
    assert render_one(str(out), 11, 1, 4)["status"] == "exists"
    assert (out / "clips" / "c00001" / "labels.json").stat().st_mtime_ns == before


def test_same_seed_same_clip(tiny, tmp_path):
    out, _ = tiny
    assert render_one(str(tmp_path), 11, 0, 4)["status"] == "written"
    a = json.loads((out / "clips" / "c00000" / "labels.json").read_text())
    b = json.loads((tmp_path / "clips" / "c00000" / "labels.json").read_text())
    assert a == b
    assert (out / "clips" / "c00000" / "frame_000003.jpg").read_bytes() == (tmp_path / "clips" / "c00000" / "frame_000003.jpg").read_bytes()


def test_plans_vary_the_conditions():
    plans = [plan_clip(0, i) for i in range(200)]
    assert len({p.scene for p in plans}) >= 5
    assert any(p.flicker for p in plans) and any(not p.flicker for p in plans)
    assert any(p.time_of_day_h > 20 or p.time_of_day_h < 5 for p in plans)
    assert {p.signal_mode for p in plans} == {"normal", "off", "blink"}
    assert any(p.glare for p in plans) and any(p.ev_mean >= 1.5 for p in plans)
