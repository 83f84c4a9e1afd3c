"""``export.select_quantization``: each candidate is built with exactly its own settings.

The rknn builds and the evaluation are stubbed here (the real builds are covered in
test_runtime.py); what is checked is the selection logic and what it asks the builder for.
"""

from __future__ import annotations

import json
import types

import torch

from tlsim.vitlr.config import VitlrConfig
from tlsim.vitlr.model import build_model, save_model_dir


def test_candidates_do_not_inherit_the_saved_choice(tmp_path, monkeypatch):
    from tlsim.deploy import export, rknn_build
    from tlsim.deploy.quant import read_quant

    torch.manual_seed(0)
    model = build_model(VitlrConfig.micro(3)).eval()
    folder = tmp_path / "vitlr3"
    save_model_dir(model, folder)
    (folder / "rknn").mkdir()
    # a previous measurement chose a hybrid build
    (folder / "rknn" / "quant.json").write_text(
        json.dumps(
            {
                "algorithm": "normal",
                "method": "channel",
                "auto_hybrid": False,
                "fp16_through": "dark3",
                "head_fp16": "outputs",
            }
        )
    )
    built = []

    def fake_build(model_, model_dir, progress=None, quant=None, **kw):
        full = {**read_quant(model_dir), **(quant or {})}  # what the real build does with quant
        built.append(full)
        return types.SimpleNamespace(quant=full, release=lambda: None, name="rknn")

    # accuracy by setting: plain INT8 loses 3 points, the head in float16 0.5, the backbone in float16 nothing more
    def fake_eval(stream, clips, policy, progress=False):
        q = getattr(stream.backend, "quant", None)
        m = 0.60 if q is None else 0.60 - (0.005 if q["head_fp16"] else 0.03)
        return {"map50": m, "f1": m}, []

    monkeypatch.setattr(rknn_build.RknnBackend, "build", classmethod(lambda cls, *a, **k: fake_build(*a, **k)))
    monkeypatch.setattr(export, "evaluate_stream", fake_eval)
    monkeypatch.setattr(export, "StreamingVitlr", lambda backend, *a: types.SimpleNamespace(backend=backend))
    cands = [
        {"algorithm": "normal", "method": "channel", "auto_hybrid": False},
        {"algorithm": "normal", "method": "channel", "auto_hybrid": False, "fp16_through": "dark3"},
    ]
    cands += [{**c, "head_fp16": "outputs"} for c in cands]
    chosen, rows = export.select_quantization(model, folder, [], None, cands, progress=lambda msg: None)
    assert [(b["fp16_through"], b["head_fp16"]) for b in built] == [
        ("", ""),
        ("dark3", ""),
        ("", "outputs"),
        ("dark3", "outputs"),
    ]
    assert [round(r["delta_points"], 2) for r in rows[1:]] == [-3.0, -3.0, -0.5, -0.5]
    # within 1 point at >= 25 FPS the fastest wins: the head alone in float16, not the previous choice
    assert (chosen["fp16_through"], chosen["head_fp16"]) == ("", "outputs")


def _row(setting, delta, fps):
    return {"setting": setting, "delta_points": delta, "npu_fps_rv1126": fps}


def test_a_build_above_float_is_within_the_budget():
    from tlsim.deploy.export import choose_quantization

    # measured for a ViTLR-3 release: the head alone in float16 scored 1.5 points above float
    rows = [
        _row("int8", -7.6, 37.7),
        _row("dark3", -6.8, 31.9),
        _row("head", 1.5, 37.3),
        _row("dark3+head", -0.84, 31.6),
    ]
    assert choose_quantization(rows)["setting"] == "head"


def test_the_budget_is_a_loss_and_a_frame_rate():
    from tlsim.deploy.export import choose_quantization

    # within 1 point, the faster wins; too slow for 25 FPS is out whatever its accuracy
    assert choose_quantization([_row("a", -0.9, 30.0), _row("b", -0.1, 28.0)])["setting"] == "a"
    assert choose_quantization([_row("a", -0.9, 30.0), _row("slow", 0.0, 20.0)])["setting"] == "a"
    # none within it: the one that loses least
    assert choose_quantization([_row("a", -3.0, 37.0), _row("b", -1.5, 31.0)])["setting"] == "b"


def test_quantization_candidates_from_the_cli_options():
    from tlsim.deploy.export import quantization_candidates

    plain = quantization_candidates("normal,mmse")
    assert [c["algorithm"] for c in plain] == ["normal", "mmse"] and not any(c.get("head_fp16") for c in plain)
    also = quantization_candidates("normal", fp16_through="dark3", head_fp16="also")
    assert [(c.get("fp16_through", ""), c.get("head_fp16", "")) for c in also] == [
        ("", ""),
        ("dark3", ""),
        ("", "outputs"),
        ("dark3", "outputs"),
    ]
    only = quantization_candidates("", fp16_through="dark3,dark4", fp16_from="dark3", head_fp16="only")
    assert [(c["fp16_from"], c["fp16_through"], c["head_fp16"]) for c in only] == [
        ("dark3", "dark3", "outputs"),
        ("dark3", "dark4", "outputs"),
    ]
