"""Model cards: ``metrics.json`` and ``card.md`` of a committed ViTLR model, and their check.

    python -m tlsim.perception.card --model models/vitlr3 --eval out/eval/vitlr3.json \\
        --data data/stld [--subset 6] [--train-log runs/vitlr3/log.csv] [--note TEXT]

``metrics.json`` is the evaluation JSON on the test split (:mod:`tlsim.perception.evaluate`)
plus a ``subset`` entry: the same metrics on a few test clips that anyone can regenerate from
the dataset seed (:func:`tlsim.render.dataset.render_one` is a function of the seed and the
clip index only). :func:`reproduce_subset` regenerates those clips and re-evaluates the model;
the test suite asserts the figures match within 2 points, so a committed model cannot drift
from its card.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from tlsim.errors import TlsimError

METRICS_FILE = "metrics.json"
CARD_FILE = "card.md"
EVAL_HEADER = "## Evaluation on the test split"


def subset_clips(data: str, n: int) -> list[str]:
    """The first ``n`` test clips of the dataset (by id) -- the reproducible subset."""
    splits = json.loads((Path(data) / "splits.json").read_text(encoding="utf-8"))
    return sorted(splits["test"])[:n]


def evaluate_clips(model_dir: str | os.PathLike, root: str | os.PathLike, clip_ids: list[str]) -> dict:
    """Evaluation JSON (no FPS) of the model on the named clips of an STLD folder."""
    from tlsim.perception.data import TargetPolicy, _read_stld_clip
    from tlsim.perception.evaluate import evaluate_model, to_json
    from tlsim.perception.model import load_model_dir

    model, meta = load_model_dir(model_dir)
    clips = [_read_stld_clip(Path(root) / "clips" / cid) for cid in clip_ids]
    res, _ = evaluate_model(model, clips, TargetPolicy(**meta.get("policy", {})))
    return to_json(res, model.cfg.name, "subset", None)


def reproduce_subset(model_dir: str | os.PathLike, workdir: str | os.PathLike) -> tuple[dict, dict]:
    """Regenerate the card's subset clips into ``workdir`` and evaluate -> (card figures, new figures)."""
    from tlsim.render.dataset import render_one

    metrics = json.loads((Path(model_dir) / METRICS_FILE).read_text(encoding="utf-8"))
    sub = metrics["subset"]
    for cid in sub["clips"]:
        render_one(str(workdir), int(sub["dataset_seed"]), int(cid[1:]), int(sub["frames_per_clip"]))
    return sub, evaluate_clips(model_dir, workdir, sub["clips"])


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def card_markdown(name: str, config: dict, metrics: dict, dataset_card: str, log_rows: list[dict], note: str,
                  history: list[str] = (), extra_cards: dict[str, str] | None = None) -> str:
    """The model card. ``extra_cards`` maps each ``--extra-data`` folder of the training run to
    its dataset card text, so the card names how that data was made too."""
    train = config.get("train", {})
    cmd = config.get("command") or train.get("command") or ""
    lines = [f"# {name}", "", note.strip() if note else "", "",
             "## Model", "",
             f"ViTLR, {config['model']['size']} size, n = {config['model']['frames']} frames, input "
             f"{config['model']['input_w']} x {config['model']['input_h']}, {config['model']['state_set']}-state set "
             "(red, yellow, green, off). Architecture: tlsim/perception/README.md.", "",
             "## Training", "", "```", *history, cmd, "```", ""]
    if history:
        lines += ["The commands ran in this order (the later ones with `--resume` continue the same run folder).", ""]
    if config.get("train_time_s") is not None:
        threads = train.get("threads", 1)
        # the run's own thread count; whether the machine was shared is the card's note to tell
        lines += [f"Training time: {config['train_time_s'] / 3600:.2f} h on this project's 2-core CPU machine "
                  f"(torch 2.13 CPU, {threads} thread{'s' if threads != 1 else ''}).", ""]
    if log_rows:
        keys = list(log_rows[0])
        lines += ["Validation per epoch (`log.csv`):", "", "| " + " | ".join(keys) + " |",
                  "| " + " | ".join("---" for _ in keys) + " |"]
        lines += ["| " + " | ".join(str(r[k]) for k in keys) + " |" for r in log_rows]
        lines += [""]
    lines += ["## Data", "", dataset_card.strip().splitlines()[2] if dataset_card else "", ""]
    for folder, text in (extra_cards or {}).items():
        made = text.strip().splitlines()[2] if text.strip() else "(its card.md is missing)"
        lines += [f"Extra training data (`--extra-data {folder}`, train split only): {made}", ""]
    lines += [EVAL_HEADER, "", "```",
              f"python -m tlsim.perception.evaluate --model models/{name} --data data/stld --split test "
              f"--json out/eval/{name}.json", "```", "",
              f"{metrics['n_images']} frames, {metrics['n_gt']} labelled lights (visibility >= 0.2, >= 2 px, state in view).", "",
              "| metric | value [%] |", "| --- | --- |",
              f"| mAP@0.5 | {_pct(metrics['map50'])} |", f"| precision | {_pct(metrics['precision'])} |",
              f"| recall | {_pct(metrics['recall'])} |", f"| F1 | {_pct(metrics['f1'])} |",
              f"| best-F1 score threshold | {metrics['score_threshold']:.3f} |", "",
              "| subset | mAP@0.5 | precision | recall | F1 | lights |", "| --- | --- | --- | --- | --- | --- |"]
    for group in ("by_distance", "by_range", "by_scenario", "by_condition"):
        for k, v in metrics.get(group, {}).items():
            lines.append(f"| {k} | {_pct(v['map50'])} | {_pct(v['precision'])} | {_pct(v['recall'])} | "
                         f"{_pct(v['f1'])} | {v['n_gt']} |")
    ap = metrics.get("ap", {})
    if ap:
        lines += ["", "AP@0.5 per state: " + ", ".join(f"{k} {_pct(v)}" for k, v in ap.items()) + "."]
    if metrics.get("errors"):
        from tlsim.perception.evaluate import error_tables

        lines += error_tables({name: metrics})
    if "fps" in metrics:
        f = metrics["fps"]
        lines += ["", f"Torch CPU speed ({f['threads']} threads, {f['input']}): {f['torch_streaming']:.1f} FPS streaming, "
                  f"{f['torch_full']:.1f} FPS running all n backbones."]
    sub = metrics["subset"]
    lines += ["", "## Reproducible subset", "",
              f"Clips {', '.join(sub['clips'])} of `python -m tlsim.render.dataset --seed {sub['dataset_seed']}` "
              f"({sub['frames_per_clip']} frames each) regenerate from the seed alone (labels exactly; llvmpipe's "
              "rasterisation may change a few pixels by a few levels); on them this model scores mAP@0.5 "
              f"{_pct(sub['map50'])} %, F1 {_pct(sub['f1'])} %. tests/perception/test_committed_models.py regenerates "
              "them and checks these figures within 2 points.", ""]
    return "\n".join(lines)


def refreshed_card(old: str, new: str, note: str = "") -> str:
    """``old`` card text above its evaluation section, then ``new``'s evaluation section
    (opened by ``note`` when given)."""
    if EVAL_HEADER not in old:
        raise TlsimError(f"the card has no '{EVAL_HEADER}' section to replace", "write the card afresh (without --keep-text)")
    section = new[new.index(EVAL_HEADER) + len(EVAL_HEADER):]
    if note:
        section = "\n\n" + note.strip() + section
    return old[:old.index(EVAL_HEADER)] + EVAL_HEADER + section


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m tlsim.perception.card", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True)
    p.add_argument("--eval", required=True, help="the evaluation JSON of the test split")
    p.add_argument("--data", default="data/stld")
    p.add_argument("--subset", type=int, default=6, help="test clips in the reproducible subset (default 6)")
    p.add_argument("--train-log", default="", help="the run's log.csv for the per-epoch table")
    p.add_argument("--note", default="", help="a paragraph for the top of the card (how it was trained, caveats)")
    p.add_argument("--history", action="append", default=[], help="an earlier command of the same run (repeatable, in order)")
    p.add_argument("--keep-text", action="store_true",
                   help="re-evaluation of an unchanged model: keep the card's text above the evaluation "
                        "(note, training, data) and replace only the evaluation; --note then opens the evaluation")
    args = p.parse_args(argv)
    try:
        import csv

        from tlsim.fsutil import atomic_write_text

        model_dir = Path(args.model)
        config = json.loads((model_dir / "config.json").read_text(encoding="utf-8"))
        metrics = json.loads(Path(args.eval).read_text(encoding="utf-8"))
        metrics.pop("compare", None)
        ids = subset_clips(args.data, args.subset)
        labels = json.loads((Path(args.data) / "clips" / ids[0] / "labels.json").read_text(encoding="utf-8"))
        data_card = (Path(args.data) / "card.md").read_text(encoding="utf-8") if (Path(args.data) / "card.md").is_file() else ""
        seed = int(data_card.split("--seed ")[1].split("`")[0].split()[0]) if "--seed " in data_card else 0
        sub = evaluate_clips(model_dir, args.data, ids)
        metrics["subset"] = {"clips": ids, "dataset_seed": seed, "frames_per_clip": len(labels["frames"]),
                             "map50": sub["map50"], "f1": sub["f1"], "precision": sub["precision"], "recall": sub["recall"]}
        rows = []
        if args.train_log and Path(args.train_log).is_file():
            with open(args.train_log, newline="") as fh:
                rows = list(csv.DictReader(fh))
        name = config["model"]["name"]
        extra = {}
        for folder in (f.strip() for f in str(config.get("train", {}).get("extra_data", "")).split(",")):
            if folder:
                path = Path(folder) / "card.md"
                extra[folder] = path.read_text(encoding="utf-8") if path.is_file() else ""
        if args.keep_text:
            text = refreshed_card((model_dir / CARD_FILE).read_text(encoding="utf-8"),
                                  card_markdown(name, config, metrics, data_card, rows, "", args.history, extra), args.note)
        else:
            text = card_markdown(name, config, metrics, data_card, rows, args.note, args.history, extra)
        # metrics.json is written only once the card is known to be writable as well
        atomic_write_text(model_dir / METRICS_FILE, json.dumps(metrics, indent=1) + "\n")
        atomic_write_text(model_dir / CARD_FILE, text)
        print(f"{model_dir / METRICS_FILE}, {model_dir / CARD_FILE}: test mAP@0.5 {metrics['map50']:.4f}, "
              f"subset ({len(ids)} clips) {sub['map50']:.4f}")
    except (TlsimError, OSError, KeyError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
