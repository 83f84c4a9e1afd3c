"""The selector's accuracy by distance to the stop line, on hand-built frame streams."""

import pytest

from tlsim.selector.stats import DISTANCE_BIN_LABELS, DISTANCE_BINS_M, SelectorStats, distance_bin
from tlsim.signals import SignalState as S

DT = 1 / 15


def test_the_bins_and_their_edges():
    assert DISTANCE_BINS_M == (0, 50, 100, 150, 200)
    assert DISTANCE_BIN_LABELS == ("0-50", "50-100", "100-150", "150-200")
    # A bin holds its lower edge; the last one holds 200 m too; past it nothing is binned.
    assert [distance_bin(d) for d in (0.0, 49.99, 50.0, 99.9, 100.0, 150.0, 199.9, 200.0)] == [0, 0, 1, 1, 2, 3, 3, 3]
    assert distance_bin(200.01) is None and distance_bin(1e4) is None
    # A just-crossed line (negative distance) still governs: the first bin.
    assert distance_bin(-2.5) == 0


def test_counts_per_bin():
    st = SelectorStats()
    st.update_distance(S.RED, S.RED, 10.0)  # correct
    st.update_distance(S.RED, S.GREEN, 49.0)  # wrong
    st.update_distance(S.GREEN, S.GREEN, 50.0)  # correct, in 50-100
    st.update_distance(S.GREEN, S.UNKNOWN, 120.0)  # unknown
    st.update_distance(S.UNKNOWN, S.UNKNOWN, 130.0)  # unknown (the headline's rule)
    st.update_distance(S.UNKNOWN, S.RED, 140.0)  # wrong: an unknown truth is never matched
    st.update_distance(S.RED, S.RED, 200.0)  # the last bin holds 200 m
    st.update_distance(S.RED, S.RED, 200.5)  # past 200 m: not counted
    st.update_distance(None, S.RED, 20.0)  # no truth: not counted
    b = st.summary()["by_distance"]
    assert list(b) == list(DISTANCE_BIN_LABELS)
    assert b["0-50"] == {"frames": 2, "correct": 1, "wrong": 1, "unknown": 0, "accuracy": 0.5}
    assert b["50-100"] == {"frames": 1, "correct": 1, "wrong": 0, "unknown": 0, "accuracy": 1.0}
    assert b["100-150"] == {"frames": 3, "correct": 0, "wrong": 1, "unknown": 2, "accuracy": 0.0}
    assert b["150-200"] == {"frames": 1, "correct": 1, "wrong": 0, "unknown": 0, "accuracy": 1.0}


def test_empty_bins_give_none():
    b = SelectorStats().summary()["by_distance"]
    assert all(v == {"frames": 0, "correct": 0, "wrong": 0, "unknown": 0, "accuracy": None} for v in b.values())
    st = SelectorStats()
    for _ in range(3):
        st.update_distance(S.GREEN, S.GREEN, 75.0)
    st.update_distance(S.GREEN, S.RED, 75.0)
    b = st.summary()["by_distance"]
    assert b["50-100"]["accuracy"] == 0.75
    assert b["0-50"]["accuracy"] is None and b["100-150"]["accuracy"] is None and b["150-200"]["accuracy"] is None


def _stream():
    """A red-to-green approach from 180 m to 0 m, with a green blip, an unknown spell and a late green."""
    truths = [S.RED] * 80 + [S.GREEN] * 40
    shown = [S.UNKNOWN] * 20 + [S.RED] * 30 + [S.GREEN] * 3 + [S.RED] * 32 + [S.GREEN] * 35
    return [(i * DT, 180.0 - 1.5 * i, tr, sh) for i, (tr, sh) in enumerate(zip(truths, shown))]


@pytest.mark.parametrize("range_m", [120.0, 200.0])
def test_the_headline_is_unchanged_by_the_binned_counts(range_m):
    plain, binned = SelectorStats(), SelectorStats()
    for t, d, tr, sh in _stream():
        for st in (plain, binned):
            if d <= range_m:
                st.update(tr, sh, t, d, ("recognizer", "h#0") if sh == S.GREEN and tr == S.RED else None, "L")
            else:
                st.gap()
        binned.update_distance(tr, sh, d)
    a, b = plain.summary(), binned.summary()
    assert a.pop("by_distance") == SelectorStats().summary()["by_distance"]
    bins = b.pop("by_distance")
    assert a == b and a["false_go_frames"] == 3
    assert sum(v["frames"] for v in bins.values()) == len(_stream())
    if range_m == 200.0:  # over the same frames, the bins add up to the headline
        for key in ("frames", "correct", "wrong", "unknown"):
            assert sum(v[key] for v in bins.values()) == a[key], key
