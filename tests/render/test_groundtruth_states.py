"""The per-frame state label of a head (tlsim.render.groundtruth.visible_state)."""

import pytest

from tlsim.render.groundtruth import state_labels, visible_state
from tlsim.signals import SignalState


@pytest.mark.parametrize("char,t_s,state", [
    ("r", 3.2, SignalState.RED), ("u", 3.2, SignalState.RED_YELLOW), ("y", 3.7, SignalState.YELLOW),
    ("G", 3.7, SignalState.GREEN), ("O", 3.2, SignalState.OFF),
    # blinking: the yellow lamp is lit in the first half of each second
    ("o", 3.0, SignalState.YELLOW), ("o", 3.49, SignalState.YELLOW), ("o", 3.5, SignalState.OFF),
    ("o", 3.99, SignalState.OFF), ("o", 4.01, SignalState.YELLOW),
])
def test_visible_state(char, t_s, state):
    assert visible_state(char, t_s) is state


def test_labels_of_a_flash():
    assert state_labels(visible_state("o", 0.25)) == ("yellow", "YELLOW")
    assert state_labels(visible_state("o", 0.75)) == ("off", "OFF")
