"""``python -m tlsim.deploy.evaluate``: the evaluation of :mod:`tlsim.vitlr.evaluate` on a deployed
runtime, frame by frame through :class:`~tlsim.deploy.runtime.StreamingVitlr`.

    python -m tlsim.deploy.evaluate --model models/vitlr3 --data data/stld --split test \\
        --backend rknn --json out/eval/vitlr3_int8.json

It takes every option of ``python -m tlsim.vitlr.evaluate`` and writes the same JSON, tables and
plots; ``--backend`` picks the runtime: ``torch`` (the float model, batched: the same as
tlsim.vitlr.evaluate), ``onnx`` (onnxruntime, float) or ``rknn`` (the INT8 model in
rknn-toolkit2's simulator, built at start-up). The streaming backends see one frame at a time, as
on the vehicle; the metrics are :mod:`tlsim.vitlr.metrics`'.
"""

from __future__ import annotations

import sys

from tlsim.vitlr import evaluate as vitlr_evaluate
from tlsim.vitlr.data import load_image


def predict_clip_stream(stream, clip) -> list:
    """Detections for every frame of ``clip`` from a :class:`~tlsim.deploy.runtime.StreamingVitlr`
    (any backend), fed one frame at a time as on the vehicle."""
    stream.reset()
    return [stream.push(load_image(f.path, clip.image_format)) for f in clip.frames]


def evaluate_stream(stream, clips, policy, progress: bool = False) -> tuple[dict, list]:
    """Like :func:`tlsim.vitlr.evaluate.evaluate_model`, through a streaming runtime (torch, onnx
    or rknn backend)."""
    return vitlr_evaluate.evaluate_predictions(
        lambda c: predict_clip_stream(stream, c),
        stream.cfg,
        clips,
        policy,
        f"eval {stream.cfg.name} ({stream.backend.name})" if progress else None,
    )


def backend_evaluator(args, model, model_dir, clips, policy) -> tuple[dict, list]:
    """``--backend``: torch as tlsim.vitlr.evaluate does, the others streaming."""
    if args.backend == "torch":
        return vitlr_evaluate.torch_evaluator(args, model, model_dir, clips, policy)
    # lazy: the runtimes carry torch and onnxruntime (about 3 s to import); --help needs none of them
    from tlsim.deploy.runtime import StreamingVitlr, make_backend

    backend = make_backend(
        args.backend, model, model_dir, threads=args.threads, progress=lambda m: print(m, file=sys.stderr)
    )
    stream = StreamingVitlr(backend, model.cfg, score_threshold=0.01, max_detections=100)
    return evaluate_stream(stream, clips, policy, progress=sys.stderr.isatty())


def main(argv: list[str] | None = None) -> int:
    parser = vitlr_evaluate.build_parser(
        prog="python -m tlsim.deploy.evaluate",
        description=__doc__,
        backend_help="runtime: torch (batched), onnx or rknn (INT8 simulator), both streaming",
    )
    return vitlr_evaluate.run(parser.parse_args(argv), backend_evaluator)


if __name__ == "__main__":
    sys.exit(main())
