"""Build a built-in recognizer by its perception name (``gt-boxes``, ``vitlr1/3/5``)."""

from __future__ import annotations

from pathlib import Path

from tlsim.errors import TlsimError
from tlsim.recognition.gt_boxes import GtBoxesRecognizer

#: Perceptions with a built-in recognizer (:mod:`tlsim.loop.names` has the whole vocabulary).
RECOGNIZERS = ("gt-boxes", "vitlr1", "vitlr3", "vitlr5")
BACKENDS = ("rknn", "onnx", "torch", "int8")
MODELS_DIR = Path(__file__).resolve().parents[2] / "models"


def make_recognizer(
    perception: str = "gt-boxes",
    backend: str = "rknn",
    models_dir: Path = MODELS_DIR,
    threads: int | None = None,
    progress=None,
):
    """``gt-boxes`` (ground-truth boxes) or a trained ViTLR model from ``models_dir/<name>`` on ``backend``.

    Args:
        threads: CPU threads of torch / onnxruntime (``None``: their default).
        progress: callable(str) for start-up lines (the RKNN build takes about a minute).
    """
    if perception == "gt-boxes":
        return GtBoxesRecognizer()
    if perception not in RECOGNIZERS:
        raise TlsimError(f"unknown recognizer '{perception}'", f"use one of: {', '.join(RECOGNIZERS)}")
    if backend not in BACKENDS:
        raise TlsimError(f"unknown backend '{backend}'", f"use one of: {', '.join(BACKENDS)}")
    model = Path(models_dir) / perception
    if not (model / "weights.pt").is_file():
        raise TlsimError(
            f"model {model} has no trained weights yet",
            f"train it with `python -m tlsim.vitlr.train --frames {perception[5:]} --data data/stld --out runs/{perception}`, "
            "or use --perception gt-boxes",
        )
    # lazy: the ViTLR recognizer brings torch and onnxruntime (about 2 s and 300 MB): only for ViTLR
    from tlsim.recognition.vitlr import VitlrRecognizer

    return VitlrRecognizer(model, backend, threads=threads, progress=progress)
