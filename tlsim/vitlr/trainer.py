"""The ViTLR training run behind ``python -m tlsim.vitlr.train`` (see :mod:`tlsim.vitlr.train`).

:func:`train` runs it in steps: resume check, data, model (with ``--init``), optimiser and
schedule, then epochs of steps, each epoch ending in validation, the log row, checkpoints and
the best model folder. Everything that decides the weights (seed, batch order, augmentation
draws, the schedule) is a function of the :class:`~tlsim.vitlr.train_config.TrainConfig` and
the step, so a resumed run gives the same weights as an uninterrupted one.
"""

from __future__ import annotations

import copy
import csv
import dataclasses
import io
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from tlsim.config import to_dict
from tlsim.errors import ConfigError, TlsimError
from tlsim.fsutil import atomic_write_bytes, atomic_write_text
from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.data import TargetPolicy, read_clips
from tlsim.vitlr.dataset import AugmentConfig, VitlrDataset, collate
from tlsim.vitlr.evaluate import image_records, predict_clip
from tlsim.vitlr.losses import LossConfig, VitlrLoss
from tlsim.vitlr.metrics import evaluate
from tlsim.vitlr.model import CONFIG_FILE, WEIGHTS_FILE, build_model, count_parameters, load_model_dir, save_model_dir
from tlsim.vitlr.train_config import RUN_IDENTITY, TrainConfig, crop_size, model_config
from tlsim.vitlr.transfer import init_from


def param_groups(model, weight_decay: float, lr: float, new: frozenset = frozenset(), new_lr_mult: float = 1.0):
    """AdamW groups: decay on conv weights only (not on norms, biases, the query embedding); the
    parameters named in ``new`` (not in the --init source) at ``new_lr_mult`` times ``lr``."""
    groups = {}
    for name, p in model.named_parameters():
        decay = not (p.ndim <= 1 or name.endswith(("query_embed", "cell_pos")))
        fresh = name in new and new_lr_mult != 1.0
        g = groups.setdefault(
            (decay, fresh),
            {"params": [], "weight_decay": weight_decay if decay else 0.0, "lr": lr * (new_lr_mult if fresh else 1.0)},
        )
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
        self.model = copy.deepcopy(model).eval()
        for p in self.model.parameters():
            p.requires_grad_(False)
        self.decay = decay
        self.updates = 0

    def update(self, model) -> None:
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
    buf = io.BytesIO()
    torch.save(obj, buf)
    atomic_write_bytes(path, buf.getvalue())


def load_checkpoint(path: Path) -> dict:
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:
        raise ConfigError(
            f"{path}: cannot load checkpoint ({type(err).__name__})",
            "delete it to start over, or restore it from a backup",
        ) from None


LOG_FIELDS = (
    "epoch",
    "step",
    "lr",
    "loss",
    "focal",
    "ciou",
    "l1",
    "dense",
    "val_map50",
    "val_precision",
    "val_recall",
    "val_f1",
    "epoch_s",
    "images_per_s",
)


def append_log(path: Path, row: dict) -> None:
    """Append one row to the CSV log (whole file rewritten atomically)."""
    old = path.read_text(encoding="utf-8") if path.exists() else ""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=LOG_FIELDS)
    if not old:
        w.writeheader()
    w.writerow(
        {
            k: ("" if row.get(k) is None else (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]))
            for k in LOG_FIELDS
        }
    )
    atomic_write_text(path, old + buf.getvalue())


def validate(model, clips, policy) -> dict:
    """mAP@0.5 and best-F1 precision/recall/F1 on ``clips`` (full frames, no augmentation)."""
    was = model.training
    model.eval()
    try:
        dets = [predict_clip(model, c) for c in clips]
    finally:
        model.train(was)
    return evaluate(
        image_records(clips, dets, policy, model.cfg.state_set), model.cfg.num_states, state_names=model.cfg.states
    )


# -- the run's steps -------------------------------------------------------------------------------


def extra_train_clips(cfg: TrainConfig) -> list:
    """The train splits of the ``--extra-data`` folders, each clip id prefixed with its folder's
    name (``stld_near/c00000``) so ids stay unique next to --data's."""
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


def resume_checkpoint(cfg: TrainConfig, last_path: Path) -> dict | None:
    """``last.pt`` to continue from (None: a fresh run), after checking that ``cfg`` is that run's."""
    ck = load_checkpoint(last_path) if cfg.resume and last_path.exists() else None
    if ck is not None:
        old = ck.get("train_config", {})
        changed = [k for k in RUN_IDENTITY if k in old and old[k] != getattr(cfg, k)]
        if changed:
            k = changed[0]
            raise ConfigError(
                f"--resume: --{k.replace('_', '-')} {getattr(cfg, k)!r} differs from the run's {old[k]!r}",
                f"pass --{k.replace('_', '-')} {old[k]} or start a new --out",
            )
    return ck


def training_data(cfg: TrainConfig, mcfg: VitlrConfig, policy: TargetPolicy) -> tuple[VitlrDataset, list]:
    """(the augmented training set over --data's and --extra-data's train clips, the val clips)."""
    crop_w, crop_h = crop_size(cfg, mcfg)
    augment = AugmentConfig(enabled=cfg.augment, crop_w=crop_w, crop_h=crop_h)
    train_clips = read_clips(cfg.data, "train", cfg.data_format) + extra_train_clips(cfg)
    val_clips = read_clips(cfg.data, "val", cfg.data_format)
    if cfg.val_max_clips:
        val_clips = val_clips[: cfg.val_max_clips]
    if not train_clips:
        raise ConfigError(f"{cfg.data}: the train split is empty", "check the dataset's splits.json")
    ds = VitlrDataset(
        train_clips,
        mcfg.frames,
        (mcfg.input_w, mcfg.input_h),
        mcfg.state_set,
        policy,
        augment,
        seed=cfg.seed,
        frame_stride=mcfg.frame_stride,
        balance=cfg.balance,
        near_weight=cfg.near_weight,
        near_m=cfg.near_m,
        flicker_weight=cfg.flicker_weight,
    )
    return ds, val_clips


def initial_model(cfg: TrainConfig, mcfg: VitlrConfig, resuming: bool):
    """The seeded fresh model, initialised from ``--init`` unless resuming -> (model in training
    mode, names of the parameters the --init source lacks)."""
    torch.manual_seed(cfg.seed)
    model = build_model(mcfg)
    new_params = frozenset()
    if cfg.init:
        src, _ = load_model_dir(cfg.init)
        new_params = frozenset(k for k, _ in model.named_parameters()) - set(src.state_dict())
        if not resuming:
            skipped = init_from(model, src.state_dict(), src.cfg.frames)
            print(
                f"initialised from {cfg.init} ({src.cfg.name}); not taken: {skipped or 'none'}; "
                f"new: {len(new_params)} tensors",
                file=sys.stderr,
            )
    if cfg.channels_last:
        model = model.to(memory_format=torch.channels_last)
    model.train()
    return model, new_params


@dataclass
class EpochResult:
    """What :meth:`Trainer.run_epoch` did: summed loss terms over ``n_steps`` steps, the steps of
    the epoch done in all (a resumed epoch counts the earlier ones), whether the run stops, and
    the epoch's wall time [s]."""

    sums: dict
    n_steps: int
    step_in_epoch: int
    stop: bool
    seconds: float


class Trainer:
    """One run's state: data, model, optimiser, schedule, EMA and where the run stands.

    ``start_epoch`` / ``start_step`` say where this process continues the run (its step within
    that epoch); ``global_step`` counts every step so far, ``best_map`` is the best validation
    mAP@0.5 (-1: none yet) and ``train_time_s`` the training time of earlier processes [s].
    """

    def __init__(self, cfg: TrainConfig, argv: list[str] | None = None) -> None:
        self.cfg, self.argv = cfg, argv
        self.out = Path(cfg.out)
        self.last_path, self.best_path, self.log_path = self.out / "last.pt", self.out / "best.pt", self.out / "log.csv"
        if self.last_path.exists() and not cfg.resume:
            raise ConfigError(f"{self.last_path} exists", "pass --resume to continue that run, or choose another --out")
        self.mcfg = model_config(cfg)
        ck = resume_checkpoint(cfg, self.last_path)
        self.policy = TargetPolicy(cfg.min_visibility, cfg.min_box_px)
        loss_cfg = LossConfig(dense_weight=cfg.dense_weight)
        self.ds, self.val_clips = training_data(cfg, self.mcfg, self.policy)
        self.weights = self.ds.sample_weights() if self.ds.weighted else None
        self.steps_per_epoch = len(self.ds) // cfg.batch
        if self.steps_per_epoch < 1:
            raise ConfigError(
                f"{cfg.data}: {len(self.ds)} train frames is fewer than one batch of {cfg.batch}",
                "pass a smaller --batch",
            )
        total_steps = cfg.schedule_steps or self.steps_per_epoch * cfg.epochs
        self.model, new_params = initial_model(cfg, self.mcfg, resuming=ck is not None)
        self.criterion = VitlrLoss(loss_cfg, self.mcfg.num_states)
        self.opt = torch.optim.AdamW(
            param_groups(self.model, cfg.weight_decay, cfg.lr, new_params, cfg.new_lr_mult),
            lr=cfg.lr,
            betas=(0.9, 0.999),
        )
        self.sched = torch.optim.lr_scheduler.LambdaLR(
            self.opt, lambda s: lr_lambda(s, cfg.warmup_steps, total_steps, cfg.min_lr_ratio)
        )
        self.ema = Ema(self.model, cfg.ema_decay) if cfg.ema_decay > 0 else None
        self.start_epoch, self.start_step, self.global_step, self.best_map, self.train_time_s = 0, 0, 0, -1.0, 0.0
        if ck is not None:
            self._restore(ck)
        self.out.mkdir(parents=True, exist_ok=True)
        self.eval_model = self.ema.model if self.ema is not None else self.model
        self.describe()
        self.t_start = time.perf_counter()

    def _restore(self, ck: dict) -> None:
        self.model.load_state_dict(ck["model"])
        self.opt.load_state_dict(ck["optimizer"])
        self.sched.load_state_dict(ck["scheduler"])
        if self.ema is not None and "ema" in ck:
            self.ema.model.load_state_dict(ck["ema"])
            self.ema.updates = int(ck.get("ema_updates", 0))
        self.start_epoch, self.start_step = int(ck["epoch"]), int(ck["step_in_epoch"])
        self.global_step, self.best_map = int(ck["global_step"]), float(ck["best_map"])
        self.train_time_s = float(ck["train_time_s"])
        print(f"resumed {self.last_path}: epoch {self.start_epoch}, step {self.global_step}", file=sys.stderr)

    def describe(self) -> None:
        """The run's sampling and size, on stderr."""
        cfg, ds = self.cfg, self.ds
        if self.weights is not None:
            print(
                f"balance {cfg.balance}: state weights {np.round(ds.state_weights, 2).tolist()} "
                f"(target lights per state {ds.state_counts().tolist()}); near weight {cfg.near_weight} "
                f"under {cfg.near_m:g} m; flicker weight {cfg.flicker_weight}",
                file=sys.stderr,
            )
        print(
            f"{self.mcfg.name}: {count_parameters(self.model) / 1e6:.2f} M parameters, {len(ds)} train frames, "
            f"{len(self.val_clips)} val clips, {self.steps_per_epoch} steps/epoch",
            file=sys.stderr,
        )

    def elapsed_s(self) -> float:
        """Training time of the whole run so far [s]."""
        return self.train_time_s + (time.perf_counter() - self.t_start)

    def checkpoint(self, epoch: int, step_in_epoch: int) -> None:
        """``last.pt``: everything a resume needs to continue at ``step_in_epoch`` of ``epoch``."""
        ema = self.ema
        save_checkpoint(
            self.last_path,
            {
                "model": self.model.state_dict(),
                "optimizer": self.opt.state_dict(),
                "scheduler": self.sched.state_dict(),
                "ema": ema.model.state_dict() if ema is not None else {},
                "ema_updates": ema.updates if ema else 0,
                "epoch": epoch,
                "step_in_epoch": step_in_epoch,
                "global_step": self.global_step,
                "best_map": self.best_map,
                "train_time_s": self.elapsed_s(),
                "train_config": to_dict(self.cfg),
                "model_config": to_dict(self.mcfg),
            },
        )

    def export_meta(self, val: dict | None) -> dict:
        """The ``config.json`` entries of the model folder besides the model config."""
        argv = self.argv if self.argv is not None else sys.argv[1:]
        return {
            "policy": to_dict(self.policy),
            "train": to_dict(self.cfg),
            "command": "python -m tlsim.vitlr.train " + " ".join(argv),
            "val": None if val is None else {k: val[k] for k in ("map50", "precision", "recall", "f1", "ap")},
            "train_time_s": round(self.elapsed_s(), 1),
            "global_step": self.global_step,
        }

    def loader(self, epoch: int):
        """The batches of ``epoch`` (from ``start_step`` on in the epoch a resume starts in) -> (the
        loader, the steps of the epoch it skips)."""
        cfg, ds, weights = self.cfg, self.ds, self.weights
        ds.set_epoch(epoch)
        rng = np.random.default_rng([cfg.seed, epoch, 7])
        if weights is None:
            order = rng.permutation(len(ds))[: self.steps_per_epoch * cfg.batch]
        else:  # with replacement: an epoch is as many draws as there are frames
            order = rng.choice(len(ds), self.steps_per_epoch * cfg.batch, replace=True, p=weights / weights.sum())
        skip = self.start_step * cfg.batch if epoch == self.start_epoch else 0
        return torch.utils.data.DataLoader(
            ds,
            batch_size=cfg.batch,
            sampler=order[skip:].tolist(),
            collate_fn=collate,
            num_workers=cfg.workers,
            drop_last=True,
            persistent_workers=False,
        ), skip // cfg.batch

    def step(self, frames, targets) -> dict:
        """One optimiser step on a batch -> its loss terms."""
        cfg = self.cfg
        outputs = self.model.forward_train(frames, past_grad=cfg.past_grad)
        loss, parts = self.criterion(outputs, targets, (frames.shape[-1], frames.shape[-2]))
        if not torch.isfinite(loss):
            raise TlsimError(f"loss became {float(loss)} at step {self.global_step}", "lower --lr or check the labels")
        self.opt.zero_grad(set_to_none=True)
        loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(self.model.parameters(), cfg.grad_clip)
        self.opt.step()
        self.sched.step()
        if self.ema is not None:
            self.ema.update(self.model)
        self.global_step += 1
        return {"loss": float(loss.detach()), **{k: parts.get(k, 0.0) for k in ("focal", "ciou", "l1", "dense")}}

    def run_epoch(self, epoch: int) -> EpochResult:
        """The steps of ``epoch``, up to its end or ``--max-steps``."""
        from tqdm import tqdm  # lazy: tqdm draws the bar; nothing else here needs it

        cfg = self.cfg
        loader, step_in_epoch = self.loader(epoch)
        sums = {"loss": 0.0, "focal": 0.0, "ciou": 0.0, "l1": 0.0, "dense": 0.0}
        n_steps, t_epoch, stop = 0, time.perf_counter(), False
        bar = tqdm(
            loader,
            desc=f"epoch {epoch + 1}/{cfg.epochs}",
            initial=step_in_epoch,
            total=self.steps_per_epoch,
            unit="step",
            file=sys.stderr,
            dynamic_ncols=True,
            disable=None,
        )
        for frames, targets in bar:
            if cfg.max_steps and self.global_step >= cfg.max_steps:  # a run resumed at its step limit
                stop = True
                break
            for k, v in self.step(frames, targets).items():
                sums[k] += v
            step_in_epoch += 1
            n_steps += 1
            bar.set_postfix(loss=f"{sums['loss'] / n_steps:.3f}", lr=f"{self.sched.get_last_lr()[0]:.2e}")
            if bar.disable and self.global_step % 50 == 0:  # no terminal (a background run): a line per 50 steps
                rate = n_steps * cfg.batch / max(time.perf_counter() - t_epoch, 1e-9)
                print(
                    f"step {self.global_step}  loss {sums['loss'] / n_steps:.4f}  lr {self.sched.get_last_lr()[0]:.2e}  "
                    f"{rate:.1f} img/s",
                    file=sys.stderr,
                    flush=True,
                )
            if cfg.ckpt_every and self.global_step % cfg.ckpt_every == 0:
                self.checkpoint(epoch, step_in_epoch)
            if cfg.max_steps and self.global_step >= cfg.max_steps:
                stop = True
                break
        bar.close()
        return EpochResult(sums, n_steps, step_in_epoch, stop, time.perf_counter() - t_epoch)

    def end_epoch(self, epoch: int, res: EpochResult) -> dict | None:
        """Validation, the log row, ``best.pt`` and the model folder when validation improved, and
        ``last.pt`` -> the validation metrics (None without val clips)."""
        done_epoch = not res.stop or res.step_in_epoch >= self.steps_per_epoch
        val = validate(self.eval_model, self.val_clips, self.policy) if self.val_clips else None
        row = {
            "epoch": epoch + 1,
            "step": self.global_step,
            "lr": self.sched.get_last_lr()[0],
            "epoch_s": round(res.seconds, 1),
            "images_per_s": res.n_steps * self.cfg.batch / max(res.seconds, 1e-9),
            **{k: v / max(1, res.n_steps) for k, v in res.sums.items()},
        }
        if val is not None:
            row.update(
                {
                    "val_map50": val["map50"],
                    "val_precision": val["precision"],
                    "val_recall": val["recall"],
                    "val_f1": val["f1"],
                }
            )
        append_log(self.log_path, row)
        score = val["map50"] if val is not None and val["map50"] is not None else -1.0
        if val is None or score > self.best_map:
            self.best_map = max(self.best_map, score)
            save_checkpoint(
                self.best_path,
                {
                    "model": self.eval_model.state_dict(),
                    "epoch": epoch + 1,
                    "global_step": self.global_step,
                    "val": self.export_meta(val)["val"],
                    "model_config": to_dict(self.mcfg),
                },
            )
            save_model_dir(self.eval_model, self.out / "model", self.export_meta(val))
        self.checkpoint(epoch + 1 if done_epoch else epoch, 0 if done_epoch else res.step_in_epoch)
        print(
            f"epoch {epoch + 1}: loss {row['loss']:.4f}  val mAP@0.5 {fmt_map(score)}  best {fmt_map(self.best_map)}  "
            f"{row['images_per_s']:.1f} img/s",
            file=sys.stderr,
        )
        return val

    def export(self, last_val: dict | None) -> Path:
        """The run's model folder (the best weights; the last ones if no epoch wrote it), copied to
        ``--export`` too -> the folder."""
        model_dir = self.out / "model"
        if not (model_dir / WEIGHTS_FILE).exists():
            save_model_dir(self.eval_model, model_dir, self.export_meta(last_val))
        if self.cfg.export:
            for name in (WEIGHTS_FILE, CONFIG_FILE):
                atomic_write_bytes(Path(self.cfg.export) / name, (model_dir / name).read_bytes())
        return model_dir


def train(cfg: TrainConfig, argv: list[str] | None = None) -> dict:
    """Run (or resume) training; returns a summary dict (best val metrics, paths, time)."""
    torch.set_num_threads(cfg.threads)
    run = Trainer(cfg, argv)
    last_val = None
    for epoch in range(run.start_epoch, cfg.epochs):
        res = run.run_epoch(epoch)
        last_val = run.end_epoch(epoch, res)
        if res.stop:
            break
    model_dir = run.export(last_val)
    return {
        "best_map50": run.best_map,
        "global_step": run.global_step,
        "model_dir": str(model_dir),
        "out": str(run.out),
    }


def fmt_map(v: float) -> str:
    """A validation mAP for the log lines ('-': none yet)."""
    return "-" if v is None or v < 0 else f"{v:.4f}"
