"""The dataset writer end to end on a tiny budget: labels schema, splits, card, resume, determinism."""

import json

import pytest

from tlsim.errors import TlsimError
from tlsim.render.dataset import generate, main, plan_clip, render_one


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
                assert set(light) >= {
                    "head_id",
                    "box",
                    "state",
                    "state6",
                    "visibility",
                    "distance_m",
                    "occluded",
                    "truncated",
                    "blurred",
                    "small",
                    "flickered_dark",
                    "relevant",
                    "arrow",
                }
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
    assert (out / "clips" / "c00000" / "frame_000003.jpg").read_bytes() == (
        tmp_path / "clips" / "c00000" / "frame_000003.jpg"
    ).read_bytes()


def test_plans_vary_the_conditions():
    plans = [plan_clip(0, i) for i in range(200)]
    assert len({p.scene for p in plans}) >= 5
    assert any(p.flicker for p in plans) and any(not p.flicker for p in plans)
    assert any(p.time_of_day_h > 20 or p.time_of_day_h < 5 for p in plans)
    assert {p.signal_mode for p in plans} == {"normal", "off", "blink"}
    assert any(p.glare for p in plans) and any(p.ev_mean >= 1.5 for p in plans)


def test_the_default_plan_stream_is_unchanged():
    """data/stld (seed 0) must regenerate as trained and evaluated: clip 197 is a dark signal."""
    p = plan_clip(0, 197)
    assert (p.seed, p.scene, p.signal_mode, p.approach_m) == (601384250, "cross4", "off", 37.686429851193346)


def test_near_rare_mix_moves_only_distance_and_signal_mode():
    default = [plan_clip(3, i) for i in range(300)]
    near = [plan_clip(3, i, mix="near-rare") for i in range(300)]
    for d, n in zip(default, near):
        assert (n.seed, n.scene, n.time_of_day_h, n.flicker, n.weather) == (
            d.seed,
            d.scene,
            d.time_of_day_h,
            d.flicker,
            d.weather,
        )
        assert 12 <= n.approach_m <= 80
    share_near = sum(n.approach_m < 45 for n in near) / len(near)
    share_dark = sum(n.signal_mode != "normal" for n in near) / len(near)
    assert 0.65 < share_near < 0.85 and 0.5 < share_dark < 0.7
    assert sum(d.signal_mode != "normal" for d in default) / len(default) < 0.25
    with pytest.raises(TlsimError, match="mix 'far'"):
        plan_clip(3, 0, mix="far")


def test_train_only_extra_data_and_its_identity(tiny, tmp_path, capsys):
    out = tmp_path / "near"
    stats = generate(str(out), clips=2, frames=2, seed=5, workers=1, mix="near-rare", train_only=True)
    splits = json.loads((out / "splits.json").read_text())
    assert splits == {"train": ["c00000", "c00001"], "val": [], "test": []}
    assert stats["train"]["clips"] == 2 and stats["val"]["clips"] == 0
    assert json.loads((out / "dataset.json").read_text()) == {
        "seed": 5,
        "frames_per_clip": 2,
        "mix": "near-rare",
        "train_only": True,
        "cameras": ["wide"],
    }
    assert "--mix near-rare --train-only" in (out / "card.md").read_text()
    labels = json.loads((out / "clips" / "c00001" / "labels.json").read_text())
    assert labels["plan"]["approach_m"] == plan_clip(5, 1, labels["attempt"], "near-rare").approach_m
    # resuming with other flags is refused before anything is rendered, in the old folder too
    with pytest.raises(TlsimError, match="mix 'near-rare', not 'default'"):
        generate(str(out), clips=3, frames=2, seed=5, workers=1)
    tiny_out, _ = tiny
    capsys.readouterr()
    assert (
        main(
            [
                "--out",
                str(tiny_out),
                "--clips",
                "3",
                "--frames-per-clip",
                "4",
                "--seed",
                "11",
                "--mix",
                "near-rare",
                "--workers",
                "1",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "mix 'default', not 'near-rare'" in err[0] and "another --out" in err[0]
    assert not (tiny_out / "clips" / "c00003").exists()


def test_a_rig_writes_each_cameras_stream_as_a_clip_in_its_clips_split(tiny, tmp_path):
    wide_out, _ = tiny
    out = tmp_path / "rig"
    stats = generate(str(out), clips=3, frames=4, seed=11, workers=1, cameras="rig")
    splits = json.loads((out / "splits.json").read_text())
    wide_splits = json.loads((wide_out / "splits.json").read_text())
    for split, ids in wide_splits.items():
        assert splits[split] == sorted(ids + [f"{c}-tele" for c in ids])
    for cid in ["c00000", "c00001", "c00002"]:
        wide = json.loads((out / "clips" / cid / "labels.json").read_text())
        tele = json.loads((out / "clips" / f"{cid}-tele" / "labels.json").read_text())
        assert (wide["camera"], tele["camera"]) == ("wide", "tele")
        assert (wide["hfov_deg"], tele["hfov_deg"]) == (40.0, 16.0)
        assert tele["clip_id"] == f"{cid}-tele" and tele["plan"] == wide["plan"]
        # the wide stream is the wide-only dataset's, frame for frame
        assert wide["frames"] == json.loads((wide_out / "clips" / cid / "labels.json").read_text())["frames"]
        assert (out / "clips" / cid / "frame_000002.jpg").read_bytes() == (
            wide_out / "clips" / cid / "frame_000002.jpg"
        ).read_bytes()
        for fw, ft in zip(wide["frames"], tele["frames"]):
            assert (fw["t_s"], fw["ego"]) == (ft["t_s"], ft["ego"])
            boxes = {l["head_id"]: l["box"] for l in fw["lights"]}
            for light in ft["lights"]:
                if light["head_id"] in boxes and not light["truncated"]:
                    w = boxes[light["head_id"]]
                    assert light["box"][2] - light["box"][0] > 2.0 * (w[2] - w[0])
    cams = {split: s["cameras"] for split, s in stats.items() if s["clips"]}
    assert all(set(c) == {"wide", "tele"} for c in cams.values())
    assert set(next(iter(cams.values()))["tele"]["distance"]) == {
        "0-20",
        "20-50",
        "50-100",
        "100-150",
        "150-200",
        "200-inf",
    }
    card = (out / "card.md").read_text()
    assert "## Cameras: lights per distance bin [m]" in card and "| tele |" in card and "--cameras rig" in card
    assert render_one(str(out), 11, 1, 4, cameras="rig")["status"] == "exists"
    with pytest.raises(TlsimError, match="cameras"):
        generate(str(out), clips=3, frames=4, seed=11, workers=1)
