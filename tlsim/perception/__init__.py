"""Moved in v0.2: the ViTLR network and its training are :mod:`tlsim.vitlr`, its deployment (ONNX,
RKNN, the NPU timing model, the streaming runtimes) :mod:`tlsim.deploy`.

Only the command-line entry points remain here, for one version, as deprecated shims that run
the new ones: ``python -m tlsim.perception.train`` (now ``tlsim.vitlr.train``), ``evaluate``
(``tlsim.vitlr.evaluate``; ``tlsim.deploy.evaluate`` for ``--backend onnx|rknn``), ``export``
(``tlsim.deploy.export``), ``calib`` (``tlsim.vitlr.calib``) and ``card`` (``tlsim.vitlr.card``).
They go in v0.3.
"""
