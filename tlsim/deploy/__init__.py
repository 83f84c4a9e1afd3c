"""ViTLR deployment: ONNX export, INT8 RKNN builds, the NPU timing model and streaming runtimes.

Modules (import them directly; nothing here does work at import time):

* :mod:`tlsim.deploy.onnx_export`: ``backbone.onnx`` + ``head.onnx`` (opset 17, static shapes),
  the op-set check, the cached export of a model folder (``ensure_onnx``).
* :mod:`tlsim.deploy.quant`: the INT8 settings (``rknn/quant.json``) and the float16 spans of
  custom hybrid builds.
* :mod:`tlsim.deploy.rknn_build`: INT8 ``rv1126b`` builds in rknn-toolkit2's simulator, the
  calibration tensors, ``RknnBackend``.
* :mod:`tlsim.deploy.npu`: the RV1126 / RV1126B latency model; :mod:`tlsim.deploy.anchors`, the
  networks it is calibrated on.
* :mod:`tlsim.deploy.runtime`: the torch, onnx and rknn backends, ``StreamingVitlr``,
  ``make_backend``.
* :mod:`tlsim.deploy.evaluate`: ``python -m tlsim.deploy.evaluate`` (``--backend onnx|rknn``).
* :mod:`tlsim.deploy.export`: ``python -m tlsim.deploy.export`` (ONNX checks, ``--rknn``
  quantization choice by measurement).

The network, its training and its metrics are :mod:`tlsim.vitlr`; this package builds on them
and is used by :mod:`tlsim.recognition`, which it does not import.
"""
