"""The false-go metric and the green-start delay on hand-built frame streams."""

from tlsim.selector.falsego import GoStats, is_false_go
from tlsim.signals import SignalState as S

DT = 1 / 15


def _feed(stats, truths, shown, t0=0.0, line="L"):
    for i, (tr, sh) in enumerate(zip(truths, shown)):
        stats.update(t0 + i * DT, tr, sh, 30.0, ("recognizer", "h#0") if is_false_go(tr, sh) else None, line)


def test_the_strict_rule():
    assert is_false_go(S.RED, S.GREEN) and is_false_go(S.RED, S.YELLOW) and is_false_go(S.RED_YELLOW, S.GREEN)
    assert is_false_go(S.YELLOW, S.GREEN)
    assert not is_false_go(S.YELLOW, S.YELLOW) and not is_false_go(S.GREEN, S.RED) and not is_false_go(S.RED, S.UNKNOWN)
    assert not is_false_go(None, S.GREEN)


def test_a_green_blip_during_a_long_red_is_a_false_go_event():
    g = GoStats()
    _feed(g, [S.RED] * 40, [S.RED] * 20 + [S.GREEN] * 3 + [S.RED] * 17)
    s = g.summary()
    assert s["false_go_frames"] == 3 and s["lag_frames"] == 0 and len(s["false_go_events"]) == 1
    ev = s["false_go_events"][0]
    assert ev["frames"] == 3 and ev["true_state"] == "RED" and ev["shown_state"] == "GREEN"
    assert ev["causes"] == {"recognizer": 3} and ev["heads"] == ["h#0"]


def test_the_reaction_lag_after_a_true_change_is_counted_apart():
    g = GoStats()
    # GREEN -> YELLOW: GREEN shown for 4 frames (0.27 s) of YELLOW; YELLOW -> RED: YELLOW shown 3 frames.
    truths = [S.GREEN] * 10 + [S.YELLOW] * 20 + [S.RED] * 20
    shown = [S.GREEN] * 14 + [S.YELLOW] * 19 + [S.RED] * 17
    _feed(g, truths, shown)
    s = g.summary()
    assert s["false_go_frames"] == 0 and s["lag_frames"] == 7 and s["strict_false_go_frames"] == 7


def test_a_change_just_outside_the_scored_range_allows_the_lag_just_inside_it():
    # The released-stack search's trial 14: red came on as the ego entered the 120 m range, and
    # the two YELLOW frames after it were counted as a false go (the allowance forgot the yellow).
    g = GoStats()
    for i in range(10):
        g.gap(i * DT, S.YELLOW)  # a line ahead, beyond the range: unscored, but the truth counts
    _feed(g, [S.RED] * 20, [S.YELLOW] * 2 + [S.RED] * 18, t0=10 * DT)
    s = g.summary()
    assert s["false_go_frames"] == 0 and s["lag_frames"] == 2
    g = GoStats()
    for _ in range(10):
        g.gap()  # no line ahead: nothing known, nothing allowed
    _feed(g, [S.RED] * 20, [S.YELLOW] * 2 + [S.RED] * 18, t0=10 * DT)
    assert g.summary()["false_go_frames"] == 2


def test_yellow_long_after_the_last_true_yellow_is_a_false_go():
    g = GoStats()
    truths = [S.YELLOW] * 5 + [S.RED] * 60
    shown = [S.YELLOW] * 5 + [S.RED] * 50 + [S.YELLOW] * 10
    _feed(g, truths, shown)
    assert g.summary()["false_go_frames"] == 10


def test_green_start_delay_and_missed_onsets():
    g = GoStats()
    # Red, then green at frame 30; GREEN shown 12 frames (0.8 s) later.
    _feed(g, [S.RED] * 30 + [S.GREEN] * 30, [S.RED] * 42 + [S.GREEN] * 18)
    s = g.summary()
    assert s["green_onsets"] == 1 and s["green_onsets_missed"] == 0
    assert abs(s["green_start_delays_s"][0] - 12 * DT) < 1e-6
    # A second onset that the episode ends on is missed; so is one cut by a line change.
    _feed(g, [S.RED] * 5 + [S.GREEN] * 3, [S.RED] * 8, t0=10.0)
    assert g.summary()["green_onsets_missed"] == 1
    _feed(g, [S.RED] * 2, [S.RED] * 2, t0=20.0, line="other")
    assert g.summary()["green_onsets"] == 2 and g.summary()["green_onsets_missed"] == 1
