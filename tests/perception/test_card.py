"""tlsim.perception.card: re-evaluating an unchanged model keeps its card's text."""

import pytest

from tlsim.errors import TlsimError
from tlsim.perception.card import EVAL_HEADER, refreshed_card

OLD = f"# vitlr1\n\nHow it was trained.\n\n## Training\n\n```\ncmd\n```\n\n{EVAL_HEADER}\n\nold table\n"
NEW = f"# vitlr1\n\n\n\n## Training\n\n```\n```\n\n{EVAL_HEADER}\n\nnew table\n"


def test_refreshed_card_keeps_the_text_and_replaces_the_evaluation():
    out = refreshed_card(OLD, NEW)
    assert out.startswith("# vitlr1\n\nHow it was trained.\n\n## Training\n\n```\ncmd\n```")
    assert out.endswith(f"{EVAL_HEADER}\n\nnew table\n") and "old table" not in out
    noted = refreshed_card(OLD, NEW, "Re-evaluated on the relabelled test split.")
    assert noted.endswith(f"{EVAL_HEADER}\n\nRe-evaluated on the relabelled test split.\n\nnew table\n")


def test_refreshed_card_needs_an_evaluation_section():
    with pytest.raises(TlsimError, match="no '## Evaluation"):
        refreshed_card("# a card without one\n", NEW)


def test_card_gives_the_runs_own_thread_count():
    from tlsim.perception.card import card_markdown

    config = {"model": {"size": "nano", "frames": 3, "input_w": 640, "input_h": 384, "state_set": "4"},
              "train": {"threads": 2}, "command": "python -m tlsim.perception.train --threads 2", "train_time_s": 5400.0}
    metrics = {"map50": 0.7, "precision": 0.8, "recall": 0.6, "f1": 0.69, "score_threshold": 0.4, "n_images": 10,
               "n_gt": 20, "subset": {"clips": ["c00001"], "dataset_seed": 0, "frames_per_clip": 30, "map50": 0.7, "f1": 0.7}}
    text = card_markdown("vitlr3", config, metrics, "", [], "note")
    assert "Training time: 1.50 h on this project's 2-core CPU machine (torch 2.13 CPU, 2 threads)." in text
    config["train"]["threads"] = 1
    assert "(torch 2.13 CPU, 1 thread)." in card_markdown("vitlr3", config, metrics, "", [], "note")
