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
