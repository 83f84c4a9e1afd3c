"""The settings of a ViTLR training run (:class:`TrainConfig`, every field a CLI flag) and the model
configuration they give.

No torch here: ``python -m tlsim.vitlr.train --help`` builds its parser from this module alone.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass, field

from tlsim.config import from_dict
from tlsim.errors import ConfigError
from tlsim.vitlr.config import VitlrConfig


@dataclass(frozen=True)
class TrainConfig:
    """Everything a training run depends on; every field is a CLI flag (``--kebab-case``)."""

    data: str = field(default="data/stld", metadata={"help": "dataset folder (STLD) or DTLD folder/label file"})
    data_format: str = field(default="stld", metadata={"help": "stld or dtld", "choices": ("stld", "dtld")})
    extra_data: str = field(
        default="",
        metadata={
            "help": "more training data: comma-separated dataset folders (in "
            "--data-format) whose train splits join --data's (e.g. one "
            "written with tlsim.render.dataset --train-only); validation "
            "stays on --data's val split"
        },
    )
    out: str = field(default="runs/vitlr3", metadata={"help": "run folder: checkpoints, log.csv, model/"})
    export: str = field(default="", metadata={"help": "also export the best model folder here (e.g. models/vitlr3)"})
    name: str = field(default="", metadata={"help": "model name (default vitlr<frames>)"})
    frames: int = field(default=3, metadata={"help": "n, frames read per prediction (1, 3, 5, 7)"})
    frame_stride: int = field(default=1, metadata={"help": "frames between two inputs"})
    size: str = field(default="nano", metadata={"help": "model size", "choices": ("nano", "tiny", "micro")})
    input_size: str = field(default="", metadata={"help": "network input WxH (default: the size's, 640x384)"})
    model: str = field(default="", metadata={"help": "model config overrides, e.g. query_stride=2,dec_layers=3"})
    state_set: str = field(
        default="4", metadata={"help": "4 (red, yellow, green, off) or 6 (DTLD)", "choices": ("4", "6")}
    )
    epochs: int = field(default=12, metadata={"help": "epochs over all train frames"})
    batch: int = field(default=8, metadata={"help": "samples per step"})
    lr: float = field(default=2e-3, metadata={"help": "peak AdamW learning rate"})
    weight_decay: float = field(default=0.05, metadata={"help": "AdamW weight decay"})
    warmup_steps: int = field(default=300, metadata={"help": "linear warm-up steps"})
    min_lr_ratio: float = field(default=0.02, metadata={"help": "final lr / peak lr of the cosine"})
    grad_clip: float = field(default=1.0, metadata={"help": "max gradient norm (0 = off)"})
    dense_weight: float = field(default=1.0, metadata={"help": "weight of the auxiliary dense loss (0 = off)"})
    ema_decay: float = field(default=0.999, metadata={"help": "EMA decay of the weights (0 = no EMA)"})
    crop: str = field(
        default="auto",
        metadata={"help": "training crop WxH, 0 for full frames, auto = half the input (320x192 at 640x384)"},
    )
    past_grad: bool = field(default=False, metadata={"help": "backprop through the past frames' backbone too"})
    channels_last: bool = field(
        default=True,
        metadata={
            "help": "train in the channels-last memory layout (same "
            "maths; faster depthwise convs on CPU, --no-channels-last "
            "for the old layout)"
        },
    )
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
    init: str = field(
        default="",
        metadata={
            "help": "initialise from a trained model folder (e.g. models/vitlr1; "
            "the temporal projection is mapped to n frames: transfer.frame_mapping)"
        },
    )
    balance: float = field(
        default=0.0,
        metadata={
            "help": "oversample rare states: a frame is drawn with weight "
            "(n_max / n_state) ** balance of its rarest light, and crops centre "
            "on rare lights alike (0 = uniform, the old behaviour)"
        },
    )
    near_weight: float = field(
        default=1.0,
        metadata={
            "help": "oversample near lights: a frame with a light nearer "
            "than --near-m is drawn with this weight (times its state "
            "weight), and crops centre on near lights alike (1 = off)"
        },
    )
    near_m: float = field(default=20.0, metadata={"help": "the distance under which --near-weight applies [m]"})
    flicker_weight: float = field(
        default=1.0,
        metadata={
            "help": "oversample lights that LED flicker leaves dark in the "
            "current frame: drawn with this weight (times the others), "
            "and crops centre on them alike (1 = off)"
        },
    )
    schedule_steps: int = field(
        default=0, metadata={"help": "length of the cosine schedule in steps (0 = epochs x steps per epoch)"}
    )
    new_lr_mult: float = field(
        default=1.0,
        metadata={
            "help": "with --init: learning-rate multiplier of the parameters "
            "the source model does not have (a path it lacks, such as "
            "--model detail=1), so they can catch up with the rest"
        },
    )

    def __post_init__(self) -> None:
        for key in ("epochs", "batch", "threads"):
            if getattr(self, key) < 1:
                raise ConfigError(
                    f"--{key.replace('_', '-')} {getattr(self, key)} is not positive", "pass a value >= 1"
                )
        if not self.new_lr_mult > 0:
            raise ConfigError(f"--new-lr-mult {self.new_lr_mult} is not positive", "pass a multiplier > 0 (1 = off)")
        if self.lr <= 0 or not 0 <= self.ema_decay < 1:
            raise ConfigError(
                f"--lr {self.lr} / --ema-decay {self.ema_decay} out of range", "use lr > 0 and 0 <= ema-decay < 1"
            )
        if self.crop != "auto":
            _parse_size(self.crop, "--crop", allow_zero=True)
        if self.input_size:
            _parse_size(self.input_size, "--input-size")


#: Fields that fix what the checkpoint is; --resume refuses to change them.
RUN_IDENTITY = (
    "frames",
    "frame_stride",
    "size",
    "model",
    "input_size",
    "state_set",
    "crop",
    "seed",
    "batch",
    "data_format",
    "init",
    "balance",
    "near_weight",
    "near_m",
    "flicker_weight",
    "extra_data",
    "new_lr_mult",
)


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


def build_parser(description: str = "") -> argparse.ArgumentParser:
    """The CLI, generated from :class:`TrainConfig`."""
    p = argparse.ArgumentParser(
        prog="python -m tlsim.vitlr.train",
        description=description,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    for f in dataclasses.fields(TrainConfig):
        flag = "--" + f.name.replace("_", "-")
        help_ = f.metadata.get("help", "") + f" (default {f.default!r})"
        if f.type in (bool, "bool"):
            action = argparse.BooleanOptionalAction if f.default else "store_true"
            p.add_argument(flag, dest=f.name, action=action, default=f.default, help=help_)
        else:
            tp = {"int": int, "float": float, "str": str}.get(
                f.type if isinstance(f.type, str) else f.type.__name__, str
            )
            p.add_argument(flag, dest=f.name, type=tp, default=f.default, choices=f.metadata.get("choices"), help=help_)
    return p


def model_config(cfg: TrainConfig) -> VitlrConfig:
    """The model the run trains: ``--size`` with the frame, input, state-set and ``--model`` settings."""
    overrides = {"frame_stride": cfg.frame_stride, "state_set": cfg.state_set}
    if cfg.input_size:
        overrides["input_w"], overrides["input_h"] = _parse_size(cfg.input_size, "--input-size")
    if cfg.name:
        overrides["name"] = cfg.name
    overrides.update(_parse_overrides(cfg.model, VitlrConfig))
    return VitlrConfig.from_size(cfg.size, frames=cfg.frames, **overrides)


def _parse_overrides(text: str, cls) -> dict:
    """``"a=1,b=x"`` -> {"a": 1, "b": "x"}, typed and checked against the fields of ``cls``."""
    own_flags = ("name", "size", "frames", "input_w", "input_h", "state_set", "frame_stride")
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in own_flags}
    raw = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        key, sep, value = item.partition("=")
        if not sep or key not in fields:
            raise ConfigError(
                f"--model: {item!r} is not an override of a model field",
                f"use key=value with a key among {', '.join(fields)} (frames, size, input size, "
                "state set and frame stride have their own flags)",
            )
        tp = fields[key].type
        conv = {"int": int, "float": float, "bool": lambda v: {"true": True, "false": False}[v.lower()]}.get(tp, str)
        try:
            raw[key] = conv(value)
        except (ValueError, KeyError):
            raise ConfigError(f"--model: {key}={value!r} is not a valid {tp}", f"write {key}=<{tp}>") from None
    base = {f.name: getattr(cls(), f.name) for f in dataclasses.fields(cls)}
    from_dict(cls, {**base, **raw}, source="--model")  # type and range check
    return raw
