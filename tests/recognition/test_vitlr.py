"""Per-camera models: a model folder's cameras.json hands a rig camera's stream to another model,
and a bad file is a named error before any backend is built."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from tlsim.errors import ConfigError
from tlsim.loop.rig_sensing import RigRecognizer
from tlsim.recognition.vitlr import CAMERAS_FILE, VitlrRecognizer, camera_models
from tlsim.render.rig import default_rig

REPO = Path(__file__).resolve().parents[2]


def _copy_model(dst: Path, threshold: float | None = None) -> Path:
    dst.mkdir(parents=True)
    for name in ("weights.pt", "config.json", "metrics.json"):
        shutil.copy(REPO / "models" / "vitlr1" / name, dst / name)
    if threshold is not None:
        metrics = json.loads((dst / "metrics.json").read_text())
        metrics["score_threshold"] = threshold
        (dst / "metrics.json").write_text(json.dumps(metrics))
    return dst


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """``wide_model`` (ViTLR-1's weights) whose cameras.json gives the telephoto ``tele_model``."""
    root = tmp_path_factory.mktemp("models")
    wide = _copy_model(root / "wide_model")
    _copy_model(root / "tele_model", threshold=0.61)
    (wide / CAMERAS_FILE).write_text(json.dumps({"tele": "tele_model"}))
    return root


def test_the_named_camera_reads_with_its_own_model_and_the_others_share_the_base(models):
    base = VitlrRecognizer(models / "wide_model", "torch", threads=1)
    assert base.camera_models == {"tele": models / "tele_model"}
    rig = RigRecognizer(base, default_rig())
    tele, wide = rig.streams["tele"], rig.streams["wide"]
    assert tele.model_dir == models / "tele_model" and tele.backend_name == "torch"
    assert tele.score_threshold == pytest.approx(0.61)  # the tele model's own measured threshold
    assert wide.model_dir == base.model_dir and wide.stream is not base.stream
    assert wide.score_threshold == base.score_threshold != tele.score_threshold


@pytest.mark.parametrize(
    ("content", "match"),
    [
        ('{"tele": ', "unreadable"),
        ('["tele_model"]', "not an object"),
        ('{"tele": "../wide_model"}', "not a sibling folder name"),
        ('{"tele": 3}', "not a sibling folder name"),
        ('{"tele": "missing_model"}', "has no trained model"),
    ],
)
def test_a_bad_cameras_file_is_a_named_error_before_the_backend(tmp_path, content, match):
    folder = _copy_model(tmp_path / "m")
    (folder / CAMERAS_FILE).write_text(content)
    with pytest.raises(ConfigError, match=f"cameras.json: .*{match}") as err:
        VitlrRecognizer(folder, "torch", threads=1)
    assert "\n" not in str(err.value) and "fix:" in str(err.value)


def test_without_the_file_every_camera_reads_with_the_folders_model(tmp_path):
    folder = _copy_model(tmp_path / "m")
    assert camera_models(folder) == {}


class _Timed:
    """A recognizer stream with a model folder and an NPU timing model."""

    history_frames = 2

    def __init__(self, model_dir: str, streaming_s: float, full_s: float) -> None:
        self.model_dir, self.streaming_s, self.full_s = model_dir, streaming_s, full_s
        self.calls = 0

    def reset(self) -> None:
        pass

    def npu_latency_s(self, chip: str = "rv1126", streaming: bool = True) -> float:
        self.calls += 1
        return self.streaming_s if streaming else self.full_s


class _Base(_Timed):
    def __init__(self) -> None:
        super().__init__("wide_model", 0.030, 0.090)
        self.tele = _Timed("tele_model", 0.040, 0.120)

    def for_camera(self, camera=None):
        return self.tele if camera == "tele" else _Timed(self.model_dir, self.streaming_s, self.full_s)


class _Frame:
    def __init__(self, camera: str, t_s: float) -> None:
        self.camera, self.t_s, self.image = camera, t_s, None


def test_a_camera_with_its_own_model_is_charged_that_models_npu_time():
    rig = RigRecognizer(_Base(), default_rig())
    rig.current = "wide"
    assert rig.frame_latency_s(_Frame("wide", 0.0)) is None  # the base's streaming figure
    assert rig.frame_latency_s(_Frame("tele", 0.0)) == 0.120  # a switch: the tele model's full pass
    rig.current = "tele"
    assert rig.frame_latency_s(_Frame("tele", 0.1)) == 0.040  # its streaming pass, not the base's
    assert rig.frame_latency_s(_Frame("tele", 0.2)) == 0.040
    assert rig.streams["tele"].calls == 2  # one full pass, one streaming estimate (kept)
