"""``python -m tlsim.vitlr.train``: train ViTLR on a dataset, CPU-first.

    python -m tlsim.vitlr.train --frames 3 --data data/stld --out runs/vitlr3 \\
        [--epochs E] [--batch B] [--size nano] [--resume] [--seed S] [--max-steps N] [--threads T]

What it does, top to bottom (:mod:`tlsim.vitlr.trainer`):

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

Speed on a 2-core CPU (nano, 3 frames; see tlsim/vitlr/README.md): training reads
320 x 192 crops of the 640 x 384 frames (``--crop``; the network is translation-equivariant,
evaluation runs on full frames) and, by default, runs the backbone on the past frames without
gradient (``--past-grad`` turns it on).
"""

from __future__ import annotations

import argparse
import sys

from tlsim.errors import TlsimError
from tlsim.vitlr.train_config import TrainConfig
from tlsim.vitlr.train_config import build_parser as _build_parser


def build_parser() -> argparse.ArgumentParser:
    """The CLI, one flag per :class:`~tlsim.vitlr.train_config.TrainConfig` field."""
    return _build_parser(__doc__)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        cfg = TrainConfig(**vars(args))
        # lazy: the trainer carries torch (about 3 s to import); --help and a bad flag need none of it
        from tlsim.vitlr.trainer import fmt_map, train

        summary = train(cfg, argv)
        print(f"done: best val mAP@0.5 {fmt_map(summary['best_map50'])}, model in {summary['model_dir']}")
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted (the last checkpoint is kept; continue with --resume)", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
