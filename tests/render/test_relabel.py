"""tlsim.render.relabel: an old dataset's labels become those a fresh render writes."""

import json

import pytest

from tlsim.render.dataset import render_one
from tlsim.render.dataset_card import card_generation, dataset_stats, write_card
from tlsim.render.relabel import RelabelError, main, relabel_dataset

BLINK_CLIP = 16  # clip 16 of dataset seed 0 has its signals blinking
FRAMES = 16  # its frame 15 has a near head whose lit lamp is above the frame


def _states(labels):
    return [[(l["head_id"], l["state"], l["state6"]) for l in f["lights"]] for f in labels["frames"]]


@pytest.fixture(scope="module")
def old_dataset(tmp_path_factory):
    root = tmp_path_factory.mktemp("stld")
    assert render_one(str(root), 0, BLINK_CLIP, FRAMES)["status"] == "written"
    path = root / "clips" / "c00016" / "labels.json"
    fresh = json.loads(path.read_text())
    assert fresh["conditions"]["signal_mode"] == "blink"
    old = json.loads(path.read_text())
    for frame in old["frames"]:  # the labels of a dataset written before the change
        for light in frame["lights"]:
            light["state"], light["state6"] = "off", "OFF"
            del light["lamps_in_view"], light["state_seen"]
    path.write_text(json.dumps(old))
    splits = {"train": ["c00016"], "val": [], "test": []}
    (root / "splits.json").write_text(json.dumps(splits))
    write_card(root, dataset_stats(root, splits), "python -m tlsim.render.dataset --seed 0", 60.0, [])
    return root, fresh


def _lamps(labels):
    return [[(l["head_id"], l["lamps_in_view"], l["state_seen"]) for l in f["lights"]] for f in labels["frames"]]


def test_relabel_matches_a_fresh_render(old_dataset):
    root, fresh = old_dataset
    done = relabel_dataset(root)
    now = json.loads((root / "clips" / "c00016" / "labels.json").read_text())
    assert _states(now) == _states(fresh)
    assert _lamps(now) == _lamps(fresh)  # from the pose in the labels and the scene's geometry
    n_lights = sum(len(f["lights"]) for f in now["frames"])
    assert done == {"clips": 1, "lights": n_lights}  # every light gained the lamp fields
    n_unseen = sum(not seen for f in _lamps(now) for _, _, seen in f)
    assert n_unseen > 0
    stats = json.loads((root / "stats.json").read_text())
    assert stats["train"]["states"]["yellow"] > 0
    assert stats["train"]["flags"]["state_unseen"] == n_unseen
    assert "python -m tlsim.render.dataset --seed 0` in 1.0 min" in (root / "card.md").read_text()
    assert card_generation((root / "card.md").read_text()) == ("python -m tlsim.render.dataset --seed 0", 60.0)
    assert relabel_dataset(root) == {"clips": 0, "lights": 0}  # idempotent


def test_relabel_of_a_folder_without_a_dataset(tmp_path, capsys):
    with pytest.raises(RelabelError, match="no splits.json"):
        relabel_dataset(tmp_path)
    assert main(["--data", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fix:" in err[0]
