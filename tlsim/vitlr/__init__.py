"""ViTLR: video-based traffic light recognition, the network and its training.

Modules (import them directly; nothing here does work at import time). The network:

* :mod:`tlsim.vitlr.config`: :class:`~tlsim.vitlr.config.VitlrConfig`, the state sets.
* :mod:`tlsim.vitlr.blocks`, :mod:`tlsim.vitlr.darknet`: YOLOX blocks, CSPDarknet and PAFPN.
* :mod:`tlsim.vitlr.backbone`: one frame -> its stride-8 features.
* :mod:`tlsim.vitlr.head_layers`, :mod:`tlsim.vitlr.temporal_head`: n frames' features -> boxes
  and state logits.
* :mod:`tlsim.vitlr.model`: :class:`~tlsim.vitlr.model.Vitlr` (``backbone(frame)`` +
  ``temporal_head(features)``), model folders (``load_model_dir``), FLOPs.
* :mod:`tlsim.vitlr.transfer`: ``--init`` from a model with another frame count.
* :mod:`tlsim.vitlr.postprocess`: letterbox and decoding, numpy only, shared by the torch, ONNX
  and RKNN paths.

Data, training and evaluation:

* :mod:`tlsim.vitlr.data`: STLD (our renderer's format) and DTLD v2 readers, the target policy.
* :mod:`tlsim.vitlr.dataset`: the training set (augmentation, class balancing).
* :mod:`tlsim.vitlr.losses`: Hungarian matching, sigmoid focal loss, CIoU/GIoU, the dense loss.
* :mod:`tlsim.vitlr.train` (``python -m tlsim.vitlr.train``), :mod:`tlsim.vitlr.train_config`,
  :mod:`tlsim.vitlr.trainer`.
* :mod:`tlsim.vitlr.metrics`: mAP@0.5 (COCO 101-point), precision/recall/F1, breakdowns.
* :mod:`tlsim.vitlr.analysis`: the cause of each miss and false positive.
* :mod:`tlsim.vitlr.evaluate` (``python -m tlsim.vitlr.evaluate``), :mod:`tlsim.vitlr.report`.
* :mod:`tlsim.vitlr.card` (``python -m tlsim.vitlr.card``): model cards.
* :mod:`tlsim.vitlr.calib` (``python -m tlsim.vitlr.calib``): the INT8 calibration frames.

Deployment (ONNX, RKNN, the NPU timing model, the streaming runtimes) is :mod:`tlsim.deploy`,
which builds on this package; nothing here imports it.
"""
