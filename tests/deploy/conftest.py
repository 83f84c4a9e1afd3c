"""Fixtures for the deployment tests (ONNX, RKNN, NPU timing, streaming runtimes): a tiny
synthetic STLD dataset (:mod:`synthetic_stld`, in tests/) and few torch threads."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from synthetic_stld import write_synthetic_stld


@pytest.fixture(scope="session")
def stld_root(tmp_path_factory) -> Path:
    """A 6-clip, 8-frame, 160 x 96 STLD dataset (4 train, 1 val, 1 test clips)."""
    return write_synthetic_stld(tmp_path_factory.mktemp("stld"))


@pytest.fixture(autouse=True)
def _few_threads():
    """Keep the tests light on the shared 2-core machine."""
    old = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(old)
