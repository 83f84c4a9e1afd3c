"""The per-frame state label of a head (tlsim.render.groundtruth.visible_state, state_seen)."""

import pytest

from tlsim.render.groundtruth import state_labels, state_seen, visible_state
from tlsim.signals import SignalState


@pytest.mark.parametrize(
    "char,t_s,state",
    [
        ("r", 3.2, SignalState.RED),
        ("u", 3.2, SignalState.RED_YELLOW),
        ("y", 3.7, SignalState.YELLOW),
        ("G", 3.7, SignalState.GREEN),
        ("O", 3.2, SignalState.OFF),
        # blinking: the yellow lamp is lit in the first half of each second
        ("o", 3.0, SignalState.YELLOW),
        ("o", 3.49, SignalState.YELLOW),
        ("o", 3.5, SignalState.OFF),
        ("o", 3.99, SignalState.OFF),
        ("o", 4.01, SignalState.YELLOW),
    ],
)
def test_visible_state(char, t_s, state):
    assert visible_state(char, t_s) is state


def test_labels_of_a_flash():
    assert state_labels(visible_state("o", 0.25)) == ("yellow", "YELLOW")
    assert state_labels(visible_state("o", 0.75)) == ("off", "OFF")


ALL = (True, True, True)
NO_RED = (False, True, True)  # a near head cut by the top edge
NO_GREEN = (True, True, False)  # cut by the bottom edge


@pytest.mark.parametrize(
    "state,in_view,seen",
    [
        *((s, ALL, True) for s in SignalState),
        # red lamp outside: red looks off, red-yellow looks yellow, yellow might be red-yellow,
        # off might be red; only green is certain
        (SignalState.RED, NO_RED, False),
        (SignalState.RED_YELLOW, NO_RED, False),
        (SignalState.YELLOW, NO_RED, False),
        (SignalState.OFF, NO_RED, False),
        (SignalState.GREEN, NO_RED, True),
        # green lamp outside: red and red-yellow are both "red"; green looks off
        (SignalState.RED, NO_GREEN, True),
        (SignalState.RED_YELLOW, NO_GREEN, True),
        (SignalState.YELLOW, NO_GREEN, True),
        (SignalState.GREEN, NO_GREEN, False),
        (SignalState.OFF, NO_GREEN, False),
        *((s, (False, False, False), False) for s in SignalState),
    ],
)
def test_state_seen_from_the_lamps_in_view(state, in_view, seen):
    assert state_seen(state, in_view) is seen
