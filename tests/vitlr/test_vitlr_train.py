"""A tiny ViTLR trains (the loss goes down), checkpoints resume exactly, the evaluator writes its JSON."""

import csv
import json

import numpy as np
import pytest
import torch

from tlsim.vitlr import evaluate as evaluate_cli
from tlsim.vitlr import report, trainer
from tlsim.vitlr import train as train_cli
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.data import read_stld
from tlsim.vitlr.dataset import VitlrDataset, collate
from tlsim.vitlr.losses import LossConfig, VitlrLoss
from tlsim.vitlr.model import build_model
from tlsim.vitlr.train_config import TrainConfig


def test_tiny_vitlr_loss_goes_down(stld_root):
    torch.manual_seed(0)
    cfg = VitlrConfig.micro(frames=3)
    model = build_model(cfg).train()
    crit = VitlrLoss(LossConfig(), cfg.num_states)
    ds = VitlrDataset(read_stld(stld_root, "train"), 3, (cfg.input_w, cfg.input_h))
    frames, targets = collate([ds[i] for i in range(0, len(ds), 4)])
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3)
    losses = []
    for _ in range(25):
        loss, _ = crit(model(frames, all_layers=True), targets, (cfg.input_w, cfg.input_h))
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
    assert np.mean(losses[-3:]) < 0.6 * losses[0], losses


def _args(root, out, *extra):
    return [
        "--frames",
        "3",
        "--data",
        str(root),
        "--out",
        str(out),
        "--size",
        "micro",
        "--epochs",
        "2",
        "--batch",
        "4",
        "--workers",
        "0",
        "--threads",
        "1",
        "--warmup-steps",
        "2",
        "--ckpt-every",
        "0",
        *extra,
    ]


def _weights(path):
    return torch.load(path, map_location="cpu", weights_only=True)


def test_train_resume_is_exact(stld_root, tmp_path):
    opts = (
        "--crop",
        "96x64",
        "--balance",
        "0.5",
        "--flicker-weight",
        "2",
    )  # the weighted sampler must resume exactly too
    assert train_cli.main(_args(stld_root, tmp_path / "straight", "--max-steps", "6", *opts)) == 0
    assert train_cli.main(_args(stld_root, tmp_path / "split", "--max-steps", "3", *opts)) == 0
    ck = _weights(tmp_path / "split" / "last.pt")
    assert (ck["epoch"], ck["step_in_epoch"], ck["global_step"]) == (0, 3, 3)
    assert train_cli.main(_args(stld_root, tmp_path / "split", "--max-steps", "6", *opts, "--resume")) == 0
    a, b = _weights(tmp_path / "straight" / "last.pt"), _weights(tmp_path / "split" / "last.pt")
    assert a["global_step"] == b["global_step"] == 6
    for k in a["model"]:
        assert torch.equal(a["model"][k], b["model"][k]), k
    rows = list(csv.DictReader((tmp_path / "split" / "log.csv").open()))
    assert [r["step"] for r in rows] == ["3", "6"] and rows[0]["val_map50"] != ""


def test_train_cli_outputs_and_errors(stld_root, tmp_path, capsys):
    out = tmp_path / "run"
    assert (
        train_cli.main(
            _args(stld_root, out, "--max-steps", "10", "--crop", "0", "--export", str(tmp_path / "models" / "vitlr3"))
        )
        == 0
    )
    for name in ("last.pt", "best.pt", "log.csv", "model/weights.pt", "model/config.json"):
        assert (out / name).is_file(), name
    meta = json.loads((tmp_path / "models" / "vitlr3" / "config.json").read_text())
    assert meta["model"]["frames"] == 3 and meta["policy"]["min_visibility"] == 0.2
    assert meta["command"].startswith("python -m tlsim.vitlr.train --frames 3")
    rows = list(csv.DictReader((out / "log.csv").open()))
    assert len(rows) == 2 and float(rows[1]["loss"]) < float(rows[0]["loss"])
    assert set(_weights(out / "model" / "weights.pt")) == set(build_model(VitlrConfig.micro()).state_dict())
    capsys.readouterr()
    # an existing run is never overwritten; a changed identity is refused on resume
    assert train_cli.main(_args(stld_root, out)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "last.pt exists" in err[0] and "--resume" in err[0]
    assert train_cli.main(_args(stld_root, out, "--resume", "--crop", "0", "--seed", "5")) == 2
    assert "--seed 5" in capsys.readouterr().err
    assert train_cli.main(_args(stld_root, tmp_path / "x", "--crop", "big")) == 2
    assert "--crop" in capsys.readouterr().err
    assert train_cli.main(_args(stld_root, tmp_path / "w", "--crop", "0", "--flicker-weight", "nan")) == 2
    assert "flicker weight nan" in capsys.readouterr().err
    assert train_cli.main(_args(tmp_path / "missing", tmp_path / "y")) == 2
    assert "does not exist" in capsys.readouterr().err
    assert train_cli.main(_args(stld_root, tmp_path / "z", "--model", "query_strid=2")) == 2
    assert "query_strid" in capsys.readouterr().err


def test_extra_data_joins_the_train_split_only(stld_root, write_stld, tmp_path, capsys):
    extra = tmp_path / "stld_near"
    ids = [f"c{i:05d}" for i in range(3)]
    write_stld(extra, n_clips=3, seed=7, splits={"train": ids, "val": [], "test": []})
    cfg = TrainConfig(data=str(stld_root), extra_data=f"{extra}, ")
    clips = trainer.extra_train_clips(cfg)
    assert [c.clip_id for c in clips] == [f"stld_near/{i}" for i in ids]
    n_main = sum(len(c.frames) for c in read_stld(stld_root, "train"))
    n_extra = sum(len(c.frames) for c in clips)
    capsys.readouterr()
    assert (
        train_cli.main(
            _args(stld_root, tmp_path / "run", "--max-steps", "2", "--crop", "0", "--extra-data", str(extra))
        )
        == 0
    )
    assert f"{n_main + n_extra} train frames" in capsys.readouterr().err
    meta = json.loads((tmp_path / "run" / "model" / "config.json").read_text())
    assert meta["train"]["extra_data"] == str(extra) and "--extra-data" in meta["command"]
    # a resume must read the same data; the main folder, or an empty train split, is refused
    assert train_cli.main(_args(stld_root, tmp_path / "run", "--max-steps", "3", "--crop", "0", "--resume")) == 2
    assert "--extra-data" in capsys.readouterr().err
    assert train_cli.main(_args(stld_root, tmp_path / "x", "--extra-data", str(stld_root))) == 2
    assert "is --data itself" in capsys.readouterr().err
    empty = tmp_path / "empty"
    write_stld(empty, n_clips=2, seed=8, splits={"train": [], "val": ids[:2], "test": []})
    assert train_cli.main(_args(stld_root, tmp_path / "y", "--extra-data", str(empty))) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "train split is empty" in err[0] and "fix:" in err[0]


@pytest.fixture(scope="module")
def two_models(stld_root, tmp_path_factory):
    base = tmp_path_factory.mktemp("models")
    dirs = []
    for n in (1, 3):
        out = base / f"run{n}"
        args = _args(stld_root, out, "--max-steps", "4", "--crop", "0", "--epochs", "1")
        args[1] = str(n)
        assert train_cli.main(args) == 0
        dirs.append(out / "model")
    return dirs


def test_evaluate_cli_json_and_report(stld_root, two_models, tmp_path, capsys):
    vitlr1, vitlr3 = two_models
    path = tmp_path / "eval" / "vitlr3.json"
    rc = evaluate_cli.main(
        [
            "--model",
            str(vitlr3),
            "--data",
            str(stld_root),
            "--split",
            "test",
            "--json",
            str(path),
            "--threads",
            "1",
            "--compare",
            str(vitlr1),
        ]
    )
    assert rc == 0
    res = json.loads(path.read_text())
    for key in ("map50", "precision", "recall", "f1", "by_distance", "by_scenario", "n_frames", "n_images"):
        assert key in res, key
    assert set(res["by_distance"]) == {"0-20", "20-50", "50-100"}
    assert set(res["by_reach"]) == {"0-50", "50-100", "100-150", "150-200", "200-inf"}
    assert set(res["by_scenario"]) == {"occluded", "truncated", "blurred", "small", "flicker"}
    assert res["n_frames"] == 3 and res["n_images"] == 8 and res["fps"]["torch_streaming"] > 0
    assert res["compare"]["vitlr1"]["n_frames"] == 1
    errors = res["errors"]
    assert errors["all"]["n_gt"] == res["n_gt"] and errors["threshold"] == res["score_threshold"]
    assert sum(b["n_gt"] for b in errors["by_range"].values()) == res["n_gt"]
    assert res["nms_iou"] == 0.0
    for suffix in (".md", "_fig5_frames.png", "_fig6_distance.png", "_fig7_scenario.png"):
        assert (tmp_path / "eval" / f"vitlr3{suffix}").stat().st_size > 0, suffix
    assert "| vitlr3 | 3 |" in capsys.readouterr().out
    assert "Errors at the best-F1 threshold" in (tmp_path / "eval" / "vitlr3.md").read_text()
    nms_path = tmp_path / "eval" / "nms.json"
    assert (
        evaluate_cli.main(
            [
                "--model",
                str(vitlr3),
                "--data",
                str(stld_root),
                "--split",
                "test",
                "--json",
                str(nms_path),
                "--threads",
                "1",
                "--no-fps",
                "--no-report",
                "--nms-iou",
                "0.5",
                "--lights",
                str(tmp_path / "lights.csv"),
            ]
        )
        == 0
    )
    nms_res = json.loads(nms_path.read_text())
    assert nms_res["nms_iou"] == 0.5
    lights = list(csv.DictReader((tmp_path / "lights.csv").open()))
    assert len(lights) == nms_res["n_gt"] and lights[0]["clip"] and lights[0]["frame"].isdigit()
    assert sum(r["cause"] == "correct" for r in lights) == nms_res["errors"]["all"]["gt"]["correct"]
    capsys.readouterr()
    # labels without a camera are the wide camera's; a camera the split lacks is named
    base = ["--model", str(vitlr3), "--data", str(stld_root), "--threads", "1", "--no-fps", "--no-report"]
    assert evaluate_cli.main(base + ["--json", str(tmp_path / "wide.json"), "--camera", "wide"]) == 0
    assert json.loads((tmp_path / "wide.json").read_text())["n_images"] == res["n_images"]
    capsys.readouterr()
    assert evaluate_cli.main(base + ["--json", str(tmp_path / "tele.json"), "--camera", "tele"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no clips of camera 'tele'" in err[0] and "['wide']" in err[0]
    assert evaluate_cli.main(["--model", str(tmp_path), "--data", str(stld_root), "--json", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "config.json" in err[0] and "fix:" in err[0]


def test_frames_sweep_helper(stld_root, two_models, tmp_path):
    res = evaluate_cli.frames_sweep([str(d) for d in two_models], str(stld_root), "test")
    assert sorted(r["n_frames"] for r in res.values()) == [1, 3]
    report.plot_frames_sweep(res, tmp_path / "sweep.png")
    assert (tmp_path / "sweep.png").stat().st_size > 0


def test_new_lr_mult_speeds_up_only_the_parameters_init_lacks():
    """--new-lr-mult: a path the --init source lacks (detail=1) gets its own AdamW groups at the
    multiplied lr; the rest keep --lr, and without the flag the groups are the old two."""
    model = build_model(VitlrConfig.micro(3, detail=1))
    src = build_model(VitlrConfig.micro(3))
    new = frozenset(k for k, _ in model.named_parameters()) - set(src.state_dict())
    assert new and all(k.startswith("backbone.detail.") for k in new)
    groups = trainer.param_groups(model, 0.05, 1e-3, new, 10.0)
    ids = {id(p): k for k, p in model.named_parameters()}
    for g in groups:
        names = {ids[id(p)] for p in g["params"]}
        assert g["lr"] == pytest.approx(1e-2 if names <= new else 1e-3)
        assert names <= new or not names & new
    assert sum(len(g["params"]) for g in groups) == len(ids)
    assert len(trainer.param_groups(model, 0.05, 1e-3, new, 1.0)) == 2
    with pytest.raises(Exception, match="new-lr-mult"):
        TrainConfig(new_lr_mult=0.0)
