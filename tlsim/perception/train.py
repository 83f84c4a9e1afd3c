"""``python -m tlsim.perception.train``: train ViTLR on a dataset, CPU-first.

    python -m tlsim.perception.train --frames 3 --data data/stld --out runs/vitlr3 \\
        [--epochs E] [--batch B] [--size nano] [--resume] [--seed S] [--max-steps N] [--threads T]

What it does, top to bottom:

1. builds the model (:meth:`VitlrConfig.from_size`) and the train/val datasets;
2. AdamW (no weight decay on norms, biases and the query embedding), linear warm-up then a
   cosine decay per step, gradient clipping, an EMA of the weights (evaluated and exported);
3. each epoch: a tqdm bar over the batches, then validation mAP@0.5/F1 of the EMA weights on
   the val split, a row in ``<out>/log.csv``, ``<out>/last.pt`` (atomic; also every
   ``--ckpt-every`` steps) and, when the val mAP improved, ``<out>/best.pt``;
4. at the end it exports the best weights as a model folder (``<out>/model/`` or ``--export``):
   ``weights.pt`` (state_dict only) and ``config.json`` (model config, target policy, the
   training config and command, validation metrics, training time).

``--resume`` continues from ``<out>/last.pt`` (the same batches, augmentations and schedule as
an uninterrupted run); without it an existing ``last.pt`` is an error, never overwritten.

Speed on a 2-core CPU (nano, 3 frames; see tlsim/perception/README.md): training reads
320 x 192 crops of the 640 x 384 frames (``--crop``; the network is translation-equivariant,
evaluation runs on full frames) and, by default, runs the backbone on the past frames without
gradient (``--past-grad`` turns it on).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from tlsim.errors import ConfigError, TlsimError


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run depends on; every field is a CLI flag (``--kebab-case``)."""

    data: str = field(default="data/stld", metadata={"help": "dataset folder (STLD) or DTLD folder/label file"})
    data_format: str = field(default="stld", metadata={"help": "stld or dtld", "choices": ("stld", "dtld")})
    extra_data: str = field(default="", metadata={"help": "more training data: comma-separated dataset folders (in "
                                                        "--data-format) whose train splits join --data's (e.g. one "
                                                        "written with tlsim.render.dataset --train-only); validation "
                                                        "stays on --data's val split"})
    out: str = field(default="runs/vitlr3", metadata={"help": "run folder: checkpoints, log.csv, model/"})
    export: str = field(default="", metadata={"help": "also export the best model folder here (e.g. models/vitlr3)"})
    name: str = field(default="", metadata={"help": "model name (default vitlr<frames>)"})
    frames: int = field(default=3, metadata={"help": "n, frames read per prediction (1, 3, 5, 7)"})
    frame_stride: int = field(default=1, metadata={"help": "frames between two inputs"})
    size: str = field(default="nano", metadata={"help": "model size", "choices": ("nano", "tiny", "micro")})
    input_size: str = field(default="", metadata={"help": "network input WxH (default: the size's, 640x384)"})
    model: str = field(default="", metadata={"help": "model config overrides, e.g. query_stride=2,dec_layers=3"})
    state_set: str = field(default="4", metadata={"help": "4 (red, yellow, green, off) or 6 (DTLD)", "choices": ("4", "6")})
    epochs: int = field(default=12, metadata={"help": "epochs over all train frames"})
    batch: int = field(default=8, metadata={"help": "samples per step"})
    lr: float = field(default=2e-3, metadata={"help": "peak AdamW learning rate"})
    weight_decay: float = field(default=0.05, metadata={"help": "AdamW weight decay"})
    warmup_steps: int = field(default=300, metadata={"help": "linear warm-up steps"})
    min_lr_ratio: float = field(default=0.02, metadata={"help": "final lr / peak lr of the cosine"})
    grad_clip: float = field(default=1.0, metadata={"help": "max gradient norm (0 = off)"})
    dense_weight: float = field(default=1.0, metadata={"help": "weight of the auxiliary dense loss (0 = off)"})
    ema_decay: float = field(default=0.999, metadata={"help": "EMA decay of the weights (0 = no EMA)"})
    crop: str = field(default="auto", metadata={"help": "training crop WxH, 0 for full frames, auto = half the input "
                                                     "(320x192 at 640x384)"})
    past_grad: bool = field(default=False, metadata={"help": "backprop through the past frames' backbone too"})
    channels_last: bool = field(default=True, metadata={"help": "train in the channels-last memory layout (same "
                                                              "maths; faster depthwise convs on CPU, --no-channels-last "
                                                              "for the old layout)"})
    min_visibility: float = field(default=0.2, metadata={"help": "target policy: least visibility of a GT light"})
    min_box_px: float = field(default=2.0, metadata={"help": "target policy: least box width/height [px]"})
    seed: int = field(default=0, metadata={"help": "seed of init, order and augmentation"})
    threads: int = field(default=2, metadata={"help": "torch CPU threads"})
    workers: int = field(default=1, metadata={"help": "data loader processes (0 = in the main process)"})
    max_steps: int = field(default=0, metadata={"help": "stop after this many steps in total (0 = no limit)"})
    ckpt_every: int = field(default=500, metadata={"help": "also write last.pt every N steps (0 = per epoch only)"})
    val_max_clips: int = field(default=0, metadata={"help": "validate on the first N val clips (0 = all)"})
    augment: bool = field(default=True, metadata={"help": "training augmentation (--no-augment for tests, debugging)"})
    resume: bool = field(default=False, metadata={"help": "continue from <out>/last.pt"})
    init: str = field(default="", metadata={"help": "initialise from a trained model folder (e.g. models/vitlr1; "
                                                   "the temporal projection is mapped to n frames: model.frame_mapping)"})
    balance: float = field(default=0.0, metadata={"help": "oversample rare states: a frame is drawn with weight "
                                                      "(n_max / n_state) ** balance of its rarest light, and crops centre "
                                                      "on rare lights alike (0 = uniform, the old behaviour)"})
    near_weight: float = field(default=1.0, metadata={"help": "oversample near lights: a frame with a light nearer "
                                                          "than --near-m is drawn with this weight (times its state "
                                                          "weight), and crops centre on near lights alike (1 = off)"})
    near_m: float = field(default=20.0, metadata={"help": "the distance under which --near-weight applies [m]"})
    flicker_weight: float = field(default=1.0, metadata={"help": "oversample lights that LED flicker leaves dark in the "
                                                             "current frame: drawn with this weight (times the others), "
                                                             "and crops centre on them alike (1 = off)"})
    schedule_steps: int = field(default=0, metadata={"help": "length of the cosine schedule in steps "
                                                             "(0 = epochs x steps per epoch)"})
    new_lr_mult: float = field(default=1.0, metadata={"help": "with --init: learning-rate multiplier of the parameters "
                                                          "the source model does not have (a path it lacks, such as "
                                                          "--model detail=1), so they can catch up with the rest"})

    def __post_init__(self) -> None:
        for key in ("epochs", "batch", "threads"):
            if getattr(self, key) < 1:
                raise ConfigError(f"--{key.replace('_', '-')} {getattr(self, key)} is not positive", "pass a value >= 1")
        if not self.new_lr_mult > 0:
            raise ConfigError(f"--new-lr-mult {self.new_lr_mult} is not positive", "pass a multiplier > 0 (1 = off)")
        if self.lr <= 0 or not 0 <= self.ema_decay < 1:
            raise ConfigError(f"--lr {self.lr} / --ema-decay {self.ema_decay} out of range", "use lr > 0 and 0 <= ema-decay < 1")
        if self.crop != "auto":
            _parse_size(self.crop, "--crop", allow_zero=True)
        if self.input_size:
            _parse_size(self.input_size, "--input-size")


#: Fields that fix what the checkpoint is; --resume refuses to change them.
_RUN_IDENTITY = ("frames", "frame_stride", "size", "model", "input_size", "state_set", "crop", "seed", "batch",
                 "data_format", "init", "balance", "near_weight", "near_m", "flicker_weight", "extra_data", "new_lr_mult")


def _parse_size(text: str, flag: str, allow_zero: bool = False) -> tuple[int, int]:
    if allow_zero and str(text).strip() in ("0", ""):
        return 0, 0
    try:
        w, h = (int(v) for v in str(text).lower().split("x"))
        if w > 0 and h > 0:
            return w, h
    except ValueError:
        pass
    raise ConfigError(f"{flag} {text!r} is not WxH", f"write it like 320x192{' or 0' if allow_zero else ''}")


def crop_size(cfg: TrainConfig, mcfg) -> tuple[int, int]:
    """The training crop (W, H) [px]; (0, 0) means full frames."""
    if cfg.crop != "auto":
        return _parse_size(cfg.crop, "--crop", allow_zero=True)
    cell = math.lcm(32, mcfg.query_cell_px)
    half = lambda v: max(cell, -(-(v // 2) // cell) * cell)  # noqa: E731  half, rounded up to the cell
    return half(mcfg.input_w), half(mcfg.input_h)


def build_parser() -> argparse.ArgumentParser:
    """The CLI, generated from :class:`TrainConfig`."""
    p = argparse.ArgumentParser(prog="python -m tlsim.perception.train", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    for f in dataclasses.fields(TrainConfig):
        flag = "--" + f.name.replace("_", "-")
        help_ = f.metadata.get("help", "") + f" (default {f.default!r})"
        if f.type in (bool, "bool"):
            action = argparse.BooleanOptionalAction if f.default else "store_true"
            p.add_argument(flag, dest=f.name, action=action, default=f.default, help=help_)
        else:
            tp = {"int": int, "float": float, "str": str}.get(f.type if isinstance(f.type, str) else f.type.__name__, str)
            p.add_argument(flag, dest=f.name, type=tp, default=f.default, choices=f.metadata.get("choices"), help=help_)
    return p


# -- pieces ----------------------------------------------------------------------------------------


def model_config(cfg: TrainConfig):
    from tlsim.perception.model import VitlrConfig

    overrides = {"frame_stride": cfg.frame_stride, "state_set": cfg.state_set}
    if cfg.input_size:
        overrides["input_w"], overrides["input_h"] = _parse_size(cfg.input_size, "--input-size")
    if cfg.name:
        overrides["name"] = cfg.name
    overrides.update(_parse_overrides(cfg.model, VitlrConfig))
    return VitlrConfig.from_size(cfg.size, frames=cfg.frames, **overrides)


def _parse_overrides(text: str, cls) -> dict:
    """``"a=1,b=x"`` -> {"a": 1, "b": "x"}, typed and checked against the fields of ``cls``."""
    from tlsim.config import from_dict

    own_flags = ("name", "size", "frames", "input_w", "input_h", "state_set", "frame_stride")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in own_flags}
    raw = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        key, sep, value = item.partition("=")
        if not sep or key not in fields:
            raise ConfigError(f"--model: {item!r} is not an override of a model field",
                              f"use key=value with a key among {', '.join(fields)} (frames, size, input size, "
                              "state set and frame stride have their own flags)")
        tp = fields[key].type
        conv = {"int": int, "float": float, "bool": lambda v: {"true": True, "false": False}[v.lower()]}.get(tp, str)
        try:
            raw[key] = conv(value)
        except (ValueError, KeyError):
            raise ConfigError(f"--model: {key}={value!r} is not a valid {tp}", f"write {key}=<{tp}>") from None
    base = {f.name: getattr(cls(), f.name) for f in dataclasses.fields(cls)}
    from_dict(cls, {**base, **raw}, source="--model")  # type and range check
    return raw


def param_groups(model, weight_decay: float, lr: float, new: frozenset = frozenset(), new_lr_mult: float = 1.0):
    """AdamW groups: decay on conv weights only (not on norms, biases, the query embedding); the
    parameters named in ``new`` (not in the --init source) at ``new_lr_mult`` times ``lr``."""
    groups = {}
    for name, p in model.named_parameters():
        decay = not (p.ndim <= 1 or name.endswith(("query_embed", "cell_pos")))
        fresh = name in new and new_lr_mult != 1.0
        g = groups.setdefault((decay, fresh), {"params": [], "weight_decay": weight_decay if decay else 0.0,
                                               "lr": lr * (new_lr_mult if fresh else 1.0)})
        g["params"].append(p)
    # a fixed group order, so a resumed optimiser state lines up
    return [groups[k] for k in ((True, False), (False, False), (True, True), (False, True)) if k in groups]


def lr_lambda(step: int, warmup: int, total: int, min_ratio: float) -> float:
    """Linear warm-up to 1 over ``warmup`` steps, then cosine down to ``min_ratio`` at ``total``."""
    if step < warmup:
        return 0.001 + (1 - 0.001) * step / max(1, warmup)
    t = min(1.0, (step - warmup) / max(1, total - warmup))
    return min_ratio + (1 - min_ratio) * 0.5 * (1 + math.cos(math.pi * t))


class Ema:
    """Exponential moving average of the weights (YOLOX ``ModelEMA``: decay ramps up from 0)."""

    def __init__(self, model, decay: float) -> None:
        import copy

        self.model = copy.deepcopy(model).eval()
        for p in self.model.parameters():
            p.requires_grad_(False)
        self.decay = decay
        self.updates = 0

    def update(self, model) -> None:
        import torch

        self.updates += 1
        d = self.decay * (1 - math.exp(-self.updates / 2000))
        with torch.no_grad():
            msd = model.state_dict()
            for k, v in self.model.state_dict().items():
                if v.dtype.is_floating_point:
                    v.mul_(d).add_(msd[k].detach(), alpha=1 - d)
                else:
                    v.copy_(msd[k])


def save_checkpoint(path: Path, obj: dict) -> None:
    """torch.save to memory, then an atomic write: an interrupted save keeps the old file."""
    import torch

    from tlsim.fsutil import atomic_write_bytes

    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())


def load_checkpoint(path: Path) -> dict:
    import torch

    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:
        raise ConfigError(f"{path}: cannot load checkpoint ({type(err).__name__})",
                          "delete it to start over, or restore it from a backup") from None


LOG_FIELDS = ("epoch", "step", "lr", "loss", "focal", "ciou", "l1", "dense", "val_map50", "val_precision", "val_recall",
              "val_f1", "epoch_s", "images_per_s")


def append_log(path: Path, row: dict) -> None:
    """Append one row to the CSV log (whole file rewritten atomically)."""
    from tlsim.fsutil import atomic_write_text

    old = path.read_text(encoding="utf-8") if path.exists() else ""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=LOG_FIELDS)
    if not old:
        w.writeheader()
    w.writerow({k: ("" if row.get(k) is None else (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]))
                for k in LOG_FIELDS})
    atomic_write_text(path, old + buf.getvalue())


def validate(model, clips, policy) -> dict:
    """mAP@0.5 and best-F1 precision/recall/F1 on ``clips`` (full frames, no augmentation)."""
    from tlsim.perception.evaluate import image_records, predict_clip
    from tlsim.perception.metrics import evaluate

    was = model.training
    model.eval()
    try:
        dets = [predict_clip(model, c) for c in clips]
    finally:
        model.train(was)
    return evaluate(image_records(clips, dets, policy, model.cfg.state_set), model.cfg.num_states,
                    state_names=model.cfg.states)


# -- the run ---------------------------------------------------------------------------------------


def extra_train_clips(cfg: TrainConfig) -> list:
    """The train splits of the ``--extra-data`` folders, each clip id prefixed with its folder's
    name (``stld_near/c00000``) so ids stay unique next to --data's."""
    from tlsim.perception.data import read_clips

    clips = []
    for root in (r.strip() for r in cfg.extra_data.split(",")):
        if not root:
            continue
        if Path(root).resolve() == Path(cfg.data).resolve():
            raise ConfigError(f"--extra-data {root} is --data itself", "pass a different dataset folder")
        extra = read_clips(root, "train", cfg.data_format)
        if not extra:
            raise ConfigError(f"--extra-data {root}: the train split is empty", "check that dataset's splits.json")
        clips += [dataclasses.replace(c, clip_id=f"{Path(root).name}/{c.clip_id}") for c in extra]
    return clips


def train(cfg: TrainConfig, argv: list[str] | None = None) -> dict:
    """Run (or resume) training; returns a summary dict (best val metrics, paths, time)."""
    import numpy as np
    import torch
    from tqdm import tqdm

    from tlsim.config import to_dict
    from tlsim.perception.data import AugmentConfig, TargetPolicy, VitlrDataset, collate, read_clips
    from tlsim.perception.losses import LossConfig, VitlrLoss
    from tlsim.perception.model import build_model, count_parameters, save_model_dir

    torch.set_num_threads(cfg.threads)
    out = Path(cfg.out)
    last_path, best_path, log_path = out / "last.pt", out / "best.pt", out / "log.csv"
    if last_path.exists() and not cfg.resume:
        raise ConfigError(f"{last_path} exists", "pass --resume to continue that run, or choose another --out")
    mcfg = model_config(cfg)
    ck = load_checkpoint(last_path) if cfg.resume and last_path.exists() else None
    if ck is not None:
        old = ck.get("train_config", {})
        changed = [k for k in _RUN_IDENTITY if k in old and old[k] != getattr(cfg, k)]
        if changed:
            k = changed[0]
            raise ConfigError(f"--resume: --{k.replace('_', '-')} {getattr(cfg, k)!r} differs from the run's {old[k]!r}",
                              f"pass --{k.replace('_', '-')} {old[k]} or start a new --out")
    policy = TargetPolicy(cfg.min_visibility, cfg.min_box_px)
    crop_w, crop_h = crop_size(cfg, mcfg)
    augment = AugmentConfig(enabled=cfg.augment, crop_w=crop_w, crop_h=crop_h)
    loss_cfg = LossConfig(dense_weight=cfg.dense_weight)

    # 1. data
    train_clips = read_clips(cfg.data, "train", cfg.data_format) + extra_train_clips(cfg)
    val_clips = read_clips(cfg.data, "val", cfg.data_format)
    if cfg.val_max_clips:
        val_clips = val_clips[:cfg.val_max_clips]
    if not train_clips:
        raise ConfigError(f"{cfg.data}: the train split is empty", "check the dataset's splits.json")
    ds = VitlrDataset(train_clips, mcfg.frames, (mcfg.input_w, mcfg.input_h), mcfg.state_set, policy, augment,
                      seed=cfg.seed, frame_stride=mcfg.frame_stride, balance=cfg.balance,
                      near_weight=cfg.near_weight, near_m=cfg.near_m, flicker_weight=cfg.flicker_weight)
    weights = ds.sample_weights() if ds.weighted else None
    steps_per_epoch = len(ds) // cfg.batch
    if steps_per_epoch < 1:
        raise ConfigError(f"{cfg.data}: {len(ds)} train frames is fewer than one batch of {cfg.batch}", "pass a smaller --batch")
    total_steps = cfg.schedule_steps or steps_per_epoch * cfg.epochs

    # 2. model, optimiser, schedule, EMA
    torch.manual_seed(cfg.seed)
    model = build_model(mcfg)
    new_params = frozenset()
    if cfg.init:
        from tlsim.perception.model import init_from, load_model_dir

        src, _ = load_model_dir(cfg.init)
        new_params = frozenset(k for k, _ in model.named_parameters()) - set(src.state_dict())
        if ck is None:
            skipped = init_from(model, src.state_dict(), src.cfg.frames)
            print(f"initialised from {cfg.init} ({src.cfg.name}); not taken: {skipped or 'none'}; "
                  f"new: {len(new_params)} tensors", file=sys.stderr)
    if cfg.channels_last:
        model = model.to(memory_format=torch.channels_last)
    model.train()
    criterion = VitlrLoss(loss_cfg, mcfg.num_states)
    opt = torch.optim.AdamW(param_groups(model, cfg.weight_decay, cfg.lr, new_params, cfg.new_lr_mult),
                            lr=cfg.lr, betas=(0.9, 0.999))
    sched = torch.optim.lr_scheduler.LambdaLR(
        opt, lambda s: lr_lambda(s, cfg.warmup_steps, total_steps, cfg.min_lr_ratio))
    ema = Ema(model, cfg.ema_decay) if cfg.ema_decay > 0 else None
    start_epoch, start_step, global_step, best_map, train_time = 0, 0, 0, -1.0, 0.0
    if ck is not None:
        model.load_state_dict(ck["model"])
        opt.load_state_dict(ck["optimizer"])
        sched.load_state_dict(ck["scheduler"])
        if ema is not None and "ema" in ck:
            ema.model.load_state_dict(ck["ema"])
            ema.updates = int(ck.get("ema_updates", 0))
        start_epoch, start_step = int(ck["epoch"]), int(ck["step_in_epoch"])
        global_step, best_map, train_time = int(ck["global_step"]), float(ck["best_map"]), float(ck["train_time_s"])
        print(f"resumed {last_path}: epoch {start_epoch}, step {global_step}", file=sys.stderr)
    out.mkdir(parents=True, exist_ok=True)
    eval_model = ema.model if ema is not None else model
    if weights is not None:
        print(f"balance {cfg.balance}: state weights {np.round(ds.state_weights, 2).tolist()} "
              f"(target lights per state {ds.state_counts().tolist()}); near weight {cfg.near_weight} "
              f"under {cfg.near_m:g} m; flicker weight {cfg.flicker_weight}", file=sys.stderr)
    print(f"{mcfg.name}: {count_parameters(model) / 1e6:.2f} M parameters, {len(ds)} train frames, "
          f"{len(val_clips)} val clips, {steps_per_epoch} steps/epoch", file=sys.stderr)

    def checkpoint(epoch: int, step_in_epoch: int) -> None:
        save_checkpoint(last_path, {
            "model": model.state_dict(), "optimizer": opt.state_dict(), "scheduler": sched.state_dict(),
            "ema": ema.model.state_dict() if ema is not None else {}, "ema_updates": ema.updates if ema else 0,
            "epoch": epoch, "step_in_epoch": step_in_epoch, "global_step": global_step, "best_map": best_map,
            "train_time_s": train_time + (time.perf_counter() - t_start),
            "train_config": to_dict(cfg), "model_config": to_dict(mcfg),
        })

    def export_meta(val: dict | None) -> dict:
        return {"policy": to_dict(policy), "train": to_dict(cfg),
                "command": "python -m tlsim.perception.train " + " ".join(argv if argv is not None else sys.argv[1:]),
                "val": None if val is None else {k: val[k] for k in ("map50", "precision", "recall", "f1", "ap")},
                "train_time_s": round(train_time + (time.perf_counter() - t_start), 1), "global_step": global_step}

    # 3. epochs
    t_start = time.perf_counter()
    stop = False
    last_val = None
    for epoch in range(start_epoch, cfg.epochs):
        ds.set_epoch(epoch)
        rng = np.random.default_rng([cfg.seed, epoch, 7])
        if weights is None:
            order = rng.permutation(len(ds))[:steps_per_epoch * cfg.batch]
        else:  # with replacement: an epoch is as many draws as there are frames
            order = rng.choice(len(ds), steps_per_epoch * cfg.batch, replace=True, p=weights / weights.sum())
        skip = start_step * cfg.batch if epoch == start_epoch else 0
        loader = torch.utils.data.DataLoader(ds, batch_size=cfg.batch, sampler=order[skip:].tolist(),
                                             collate_fn=collate, num_workers=cfg.workers, drop_last=True,
                                             persistent_workers=False)
        sums = {"loss": 0.0, "focal": 0.0, "ciou": 0.0, "l1": 0.0, "dense": 0.0}
        n_steps, t_epoch = 0, time.perf_counter()
        step_in_epoch = skip // cfg.batch
        bar = tqdm(loader, desc=f"epoch {epoch + 1}/{cfg.epochs}", initial=step_in_epoch, total=steps_per_epoch,
                   unit="step", file=sys.stderr, dynamic_ncols=True, disable=None)
        for frames, targets in bar:
            if cfg.max_steps and global_step >= cfg.max_steps:  # a run resumed at its step limit
                stop = True
                break
            outputs = model.forward_train(frames, past_grad=cfg.past_grad)
            loss, parts = criterion(outputs, targets, (frames.shape[-1], frames.shape[-2]))
            if not torch.isfinite(loss):
                raise TlsimError(f"loss became {float(loss)} at step {global_step}", "lower --lr or check the labels")
            opt.zero_grad(set_to_none=True)
            loss.backward()
            if cfg.grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.grad_clip)
            opt.step()
            sched.step()
            if ema is not None:
                ema.update(model)
            global_step += 1
            step_in_epoch += 1
            n_steps += 1
            sums["loss"] += float(loss.detach())
            for k in ("focal", "ciou", "l1", "dense"):
                sums[k] += parts.get(k, 0.0)
            bar.set_postfix(loss=f"{sums['loss'] / n_steps:.3f}", lr=f"{sched.get_last_lr()[0]:.2e}")
            if bar.disable and global_step % 50 == 0:  # no terminal (a background run): a line per 50 steps
                rate = n_steps * cfg.batch / max(time.perf_counter() - t_epoch, 1e-9)
                print(f"step {global_step}  loss {sums['loss'] / n_steps:.4f}  lr {sched.get_last_lr()[0]:.2e}  "
                      f"{rate:.1f} img/s", file=sys.stderr, flush=True)
            if cfg.ckpt_every and global_step % cfg.ckpt_every == 0:
                checkpoint(epoch, step_in_epoch)
            if cfg.max_steps and global_step >= cfg.max_steps:
                stop = True
                break
        bar.close()
        epoch_s = time.perf_counter() - t_epoch
        done_epoch = not stop or step_in_epoch >= steps_per_epoch
        val = validate(eval_model, val_clips, policy) if val_clips else None
        last_val = val
        row = {"epoch": epoch + 1, "step": global_step, "lr": sched.get_last_lr()[0], "epoch_s": round(epoch_s, 1),
               "images_per_s": n_steps * cfg.batch / max(epoch_s, 1e-9),
               **{k: v / max(1, n_steps) for k, v in sums.items()}}
        if val is not None:
            row.update({"val_map50": val["map50"], "val_precision": val["precision"], "val_recall": val["recall"],
                        "val_f1": val["f1"]})
        append_log(log_path, row)
        score = val["map50"] if val is not None and val["map50"] is not None else -1.0
        if val is None or score > best_map:
            best_map = max(best_map, score)
            save_checkpoint(best_path, {"model": eval_model.state_dict(), "epoch": epoch + 1, "global_step": global_step,
                                        "val": export_meta(val)["val"], "model_config": to_dict(mcfg)})
            save_model_dir(eval_model, out / "model", export_meta(val))
        checkpoint(epoch + 1 if done_epoch else epoch, 0 if done_epoch else step_in_epoch)
        print(f"epoch {epoch + 1}: loss {row['loss']:.4f}  val mAP@0.5 {_fmt(score)}  best {_fmt(best_map)}  "
              f"{row['images_per_s']:.1f} img/s", file=sys.stderr)
        if stop:
            break

    # 4. export the best weights
    model_dir = out / "model"
    if not (model_dir / "weights.pt").exists():
        save_model_dir(eval_model, model_dir, export_meta(last_val))
    if cfg.export:
        from tlsim.fsutil import atomic_write_bytes

        for name in ("weights.pt", "config.json"):
            atomic_write_bytes(Path(cfg.export) / name, (model_dir / name).read_bytes())
    return {"best_map50": best_map, "global_step": global_step, "model_dir": str(model_dir), "out": str(out)}


def _fmt(v: float) -> str:
    return "-" if v is None or v < 0 else f"{v:.4f}"


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        cfg = TrainConfig(**vars(args))
        summary = train(cfg, argv)
        print(f"done: best val mAP@0.5 {_fmt(summary['best_map50'])}, model in {summary['model_dir']}")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted (the last checkpoint is kept; continue with --resume)", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
