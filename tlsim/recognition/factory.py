"""Build the recognizer the CLI or env asks for."""

from __future__ import annotations

from pathlib import Path

from tlsim.errors import TlsimError
from tlsim.recognition.oracle import OracleRecognizer

PERCEPTIONS = ("oracle", "vitlr1", "vitlr3", "vitlr5", "none")
BACKENDS = ("rknn", "onnx", "torch")
MODELS_DIR = Path(__file__).resolve().parents[2] / "models"


def make_recognizer(perception: str = "oracle", backend: str = "rknn", models_dir: Path = MODELS_DIR,
                    threads: int | None = None, progress=None):
    """``oracle`` (ground truth), ``none`` (no camera: returns None) or a trained ViTLR model
    from ``models/<name>`` on ``backend`` (``progress``: callable(str) for start-up lines)."""
    if perception == "none":
        return None
    if perception == "oracle":
        return OracleRecognizer()
    if perception not in PERCEPTIONS:
        raise TlsimError(f"unknown perception '{perception}'", f"use one of: {', '.join(PERCEPTIONS)}")
    if backend not in BACKENDS:
        raise TlsimError(f"unknown backend '{backend}'", f"use one of: {', '.join(BACKENDS)}")
    model = models_dir / perception
    if not (model / "weights.pt").is_file():
        raise TlsimError(f"model {model} has no trained weights yet",
                         f"train it with `python -m tlsim.perception.train --frames {perception[5:]} --data data/stld --out runs/{perception}`, "
                         "or use --perception oracle")
    from tlsim.recognition.vitlr import VitlrRecognizer

    return VitlrRecognizer(model, backend, threads=threads, progress=progress)
