"""State-confidence calibration: fitting lowers the ECE, the map keeps the order, the file
round-trips or fails with a named error, and the recognizer applies it to the scores only."""

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from tlsim.errors import TlsimError
from tlsim.vitlr.calibrate import calibrate_detections
from tlsim.vitlr.calibration import (
    CALIBRATION_FILE,
    EPS,
    METHODS,
    CalibrationError,
    PlattMap,
    StateCalibration,
    expected_calibration_error,
    fit_calibration,
    load_calibration,
    pool_adjacent_violators,
    write_reliability_diagram,
)

STATES = ("red", "yellow", "green", "off")
REPO = Path(__file__).resolve().parents[2]


def overconfident(n=4000, seed=0):
    """Detections whose raw score says sigmoid(3 z) where the truth is sigmoid(z): overconfident;
    the yellow ones are right less often than their scores say than the rest."""
    rng = np.random.default_rng(seed)
    z = rng.normal(0.5, 1.5, n)
    states = rng.integers(0, 4, n)
    truth = 1 / (1 + np.exp(-(z - 0.8 * (states == 1))))
    correct = (rng.random(n) < truth).astype(float)
    scores = 1 / (1 + np.exp(-3 * z))
    return scores, states, correct


@pytest.mark.parametrize("method", METHODS)
def test_fitting_overconfident_scores_lowers_the_ece(method):
    scores, states, correct = overconfident()
    cal = fit_calibration(scores, states, correct, STATES, method)
    raw = expected_calibration_error(scores, correct)
    # held out: fitted on the first half, measured on the second
    half = len(scores) // 2
    held = fit_calibration(scores[:half], states[:half], correct[:half], STATES, method)
    out = held.apply(scores[half:], states[half:])
    assert raw > 0.1
    assert expected_calibration_error(cal.apply(scores, states), correct) < 0.03
    assert expected_calibration_error(out, correct[half:]) < 0.05


@pytest.mark.parametrize("method", METHODS)
def test_the_map_is_monotone_in_the_score_for_every_state(method):
    scores, states, correct = overconfident(seed=1)
    cal = fit_calibration(scores, states, correct, STATES, method)
    grid = np.linspace(0.0, 1.0, 2001)
    for k in range(4):
        p = cal.apply(grid, np.full(len(grid), k))
        assert np.all(np.diff(p) >= 0)
        assert p.min() >= EPS and p.max() <= 1 - EPS
    if method.startswith("platt"):  # strictly increasing: no two detections are tied that were not
        assert np.all(np.diff(cal.apply(grid[1:-1], np.zeros(1999, int))) > 0)


def test_pool_adjacent_violators_pools_a_violation():
    centres, values, weights = pool_adjacent_violators([0.1, 0.2, 0.3, 0.4], [0, 1, 0, 1])
    assert values.tolist() == [0.0, 0.5, 1.0]
    assert weights.tolist() == [1, 2, 1]
    assert centres.tolist() == pytest.approx([0.1, 0.25, 0.4])


def test_ece_of_a_perfectly_calibrated_and_a_wrong_predictor():
    assert expected_calibration_error([0.5, 0.5, 1.0, 1.0], [0, 1, 1, 1]) == pytest.approx(0.0)
    assert expected_calibration_error([0.9, 0.9], [0, 0]) == pytest.approx(0.9)
    assert expected_calibration_error([], []) == 0.0


@pytest.mark.parametrize("method", METHODS)
def test_save_load_round_trips(tmp_path, method):
    scores, states, correct = overconfident(seed=2)
    cal = fit_calibration(scores, states, correct, STATES, method)
    path = tmp_path / CALIBRATION_FILE
    cal.save(path, {"ece_cv2": 0.01})
    back = load_calibration(path)
    assert back == cal
    assert json.loads(path.read_text())["report"] == {"ece_cv2": 0.01}
    assert np.array_equal(back.apply(scores, states), cal.apply(scores, states))


@pytest.mark.parametrize(
    "text, named",
    [
        ("{not json", "malformed JSON"),
        ('{"version": 1, "method": "platt", "states": ["red"]}', "missing key"),
        (
            '{"version": 1, "method": "platt", "states": ["red"], "params": {"shared": {"a": 1, "b": 0}}, "x": 1}',
            "unknown key",
        ),
        (
            '{"version": 1, "method": "platt", "states": ["red"], "params": {"shared": {"t": 1}}}',
            "params.shared has keys",
        ),
        (
            '{"version": 1, "method": "platt", "states": ["red"], "params": {"shared": {"a": -1, "b": 0}}}',
            "a must be positive",
        ),
        ('{"version": 1, "method": "magic", "states": ["red"], "params": {"shared": {}}}', "method 'magic' is unknown"),
    ],
)
def test_a_corrupt_file_gives_the_named_error(tmp_path, text, named):
    path = tmp_path / CALIBRATION_FILE
    path.write_text(text)
    with pytest.raises(CalibrationError, match=named) as err:
        load_calibration(path)
    msg = str(err.value)
    assert isinstance(err.value, TlsimError) and "\n" not in msg
    assert str(path) in msg and "fix: re-run `python -m tlsim.vitlr.calibrate" in msg


def test_calibrate_detections_picks_by_cross_validated_ece():
    scores, states, correct = overconfident(n=3000, seed=3)
    d = {
        "score": scores,
        "state": states,
        "correct": correct.astype(bool),
        "ignored": np.zeros(len(scores), bool),
        "clip": np.arange(len(scores)) // 50,
    }
    cal, report, probs = calibrate_detections(d, STATES)
    assert report["method"] == cal.method
    assert report["ece_cv2"] == min(report["ece_cv2_by_method"].values())
    assert report["ece_cv2"] < report["ece_raw"] and report["ece_calibrated"] < report["ece_raw"]
    assert report["detections"] == 3000 and set(report["by_state"]) == set(STATES)
    assert len(probs["cv"]) == 3000


def test_reliability_diagram_is_a_png(tmp_path):
    scores, states, correct = overconfident(n=500, seed=4)
    path = tmp_path / "calibration.png"
    write_reliability_diagram(path, {"raw": (scores, correct)}, title="t")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))  # the atomic write left no temp file


@pytest.fixture(scope="module")
def vitlr1_copy(tmp_path_factory):
    """The committed ViTLR-1's weights, config and metrics in a folder of its own (torch backend:
    no ONNX export, no RKNN build)."""
    folder = tmp_path_factory.mktemp("vitlr1")
    for name in ("weights.pt", "config.json", "metrics.json"):
        shutil.copy(REPO / "models" / "vitlr1" / name, folder / name)
    return folder


def _frames():
    """Committed 640 x 384 camera frames with lights in view (the quantization calibration set)."""
    paths = sorted((REPO / "models" / "calib").glob("w0[0-5]_f4.jpg"))
    return [cv2.cvtColor(cv2.imread(str(p)), cv2.COLOR_BGR2RGB) for p in paths]


def _run(folder):
    from tlsim.recognition.vitlr import VitlrRecognizer

    rec = VitlrRecognizer(folder, "torch", score_threshold=0.05, threads=1)
    out = []
    for image in _frames():
        rec.reset()
        out.append(rec.infer_image(image))
    return rec, out


def test_recognizer_applies_the_calibration_to_the_scores_only(vitlr1_copy):
    rec, raw = _run(vitlr1_copy)
    assert rec.calibration is None  # no file: raw scores
    cal = StateCalibration("platt", STATES, PlattMap(0.5, -0.4))
    cal.save(vitlr1_copy / CALIBRATION_FILE)
    try:
        rec2, calibrated = _run(vitlr1_copy)
    finally:
        (vitlr1_copy / CALIBRATION_FILE).unlink()
    assert rec2.calibration == cal and rec2.score_threshold == rec.score_threshold
    flat_raw = [d for frame in raw for d in frame]
    flat_cal = [d for frame in calibrated for d in frame]
    assert len(flat_raw) > 0
    assert [(d.box, d.state) for d in flat_raw] == [(d.box, d.state) for d in flat_cal]
    assert [d.score for d in flat_cal] == pytest.approx([cal(d.score) for d in flat_raw], abs=1e-6)
    assert any(abs(a.score - b.score) > 1e-3 for a, b in zip(flat_raw, flat_cal))


def test_recognizer_refuses_a_corrupt_calibration(vitlr1_copy):
    from tlsim.recognition.vitlr import VitlrRecognizer

    path = vitlr1_copy / CALIBRATION_FILE
    path.write_text('{"version": 1')
    try:
        with pytest.raises(CalibrationError, match="calibration.json: malformed JSON"):
            VitlrRecognizer(vitlr1_copy, "torch", threads=1)
    finally:
        path.unlink()


def test_only_split_renders_exactly_the_full_runs_val_clips(tmp_path, monkeypatch):
    """``--only-split val`` renders the clip indices the full 800-clip run puts in val (the same
    ids, so the same per-clip seeds), and no others."""
    from tlsim.render import dataset

    rendered = []
    monkeypatch.setattr(dataset, "_worker", lambda job: rendered.append(job[2]) or {"clip": "", "status": "failed"})
    dataset.generate(str(tmp_path / "stld"), 800, 30, 0, workers=1, only_split="val")
    full = dataset.plan_splits([f"c{i:05d}" for i in range(800)], 0)
    assert [f"c{i:05d}" for i in rendered] == full["val"] and len(rendered) == 80
    # the committed quantization set's clips are train clips of data/stld: the same split
    manifest = json.loads((REPO / "models" / "calib" / "manifest.json").read_text())
    assert manifest["split"] == "train" and all(w["clip"] in full["train"] for w in manifest["windows"])
    assert json.loads((tmp_path / "stld" / "splits.json").read_text()) == {"train": [], "val": [], "test": []}


def test_cli_refit_from_cached_detections_writes_the_file_and_the_diagram(vitlr1_copy, tmp_path, capsys):
    """A refit from ``--detections`` runs no model: it writes calibration.json (with the figures)
    and calibration.png into the model folder, and the recognizer then loads the file."""
    from tlsim.recognition.vitlr import main

    scores, states, correct = overconfident(n=2000, seed=5)
    cache = tmp_path / "dets.npz"
    np.savez(
        cache,
        score=scores,
        state=states,
        correct=correct.astype(bool),
        ignored=np.zeros(len(scores), bool),
        clip=np.arange(len(scores)) // 50,
        n_clips=np.array(40),
        score_threshold=np.array(0.38),
    )
    argv = ["--model", str(vitlr1_copy), "--data", "unused", "--detections", str(cache), "--method", "platt"]
    try:
        assert main(argv) == 0
        report = json.loads((vitlr1_copy / CALIBRATION_FILE).read_text())["report"]
        assert (vitlr1_copy / "calibration.png").read_bytes()[:4] == b"\x89PNG"
        cal = load_calibration(vitlr1_copy / CALIBRATION_FILE)
    finally:
        for name in (CALIBRATION_FILE, "calibration.png"):
            (vitlr1_copy / name).unlink(missing_ok=True)
    assert cal.method == "platt" and report["detections"] == 2000 and report["clips"] == 40
    assert report["ece_cv2"] < report["ece_raw"] and report["score_threshold_raw"] == 0.38
    assert report["command"].startswith("python -m tlsim.recognition.vitlr --model")
    assert '"ece_cv2"' in capsys.readouterr().out


def test_the_network_layer_cli_sends_deployed_backends_to_the_recognizer(capsys):
    from tlsim.vitlr.calibrate import main

    assert main(["--model", "models/vitlr3", "--data", "data/stld", "--backend", "onnx"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--backend onnx is a deployed runtime" in err
    assert "python -m tlsim.recognition.vitlr" in err
