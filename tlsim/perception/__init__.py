"""ViTLR: video-based traffic light recognition (model, losses, data, training, evaluation).

Modules (import them directly; nothing here does work at import time):

* :mod:`tlsim.perception.model`: :class:`~tlsim.perception.model.VitlrConfig` and
  :class:`~tlsim.perception.model.Vitlr` (``backbone(frame)`` + ``temporal_head(features)``).
* :mod:`tlsim.perception.losses`: Hungarian matching, sigmoid focal loss, CIoU/GIoU.
* :mod:`tlsim.perception.postprocess`: pre-processing (letterbox) and decoding of the query
  outputs into detections; numpy only, shared by the torch, ONNX and RKNN paths.
* :mod:`tlsim.perception.data`: STLD (our renderer's format) and DTLD v2 readers, training dataset.
* :mod:`tlsim.perception.metrics`: mAP@0.5 (COCO 101-point), precision/recall/F1, breakdowns.
* :mod:`tlsim.perception.train`: ``python -m tlsim.perception.train``.
* :mod:`tlsim.perception.evaluate`: ``python -m tlsim.perception.evaluate``.
* :mod:`tlsim.perception.export`: ONNX export (opset 17, static shapes) of backbone and head.
"""
