"""The HD map's programmed yellow time per signal group (SignalGroup.yellow_s)."""

from tlsim.hdmap import HDMap
from tlsim.hdmap.build import program_yellow_s
from tlsim.scenes import load_scene


def test_consecutive_yellow_phases_add_up_and_the_shortest_counts():
    programs = [["GrG", "yrG", "yrG", "rGr", "ryr"], ["Gr", "yr", "rG"]]
    durations = [[30.0, 2.0, 1.5, 20.0, 3.0], [10.0, 4.0, 10.0]]
    assert program_yellow_s(programs, durations, 0) == 3.5  # 2 + 1.5 in the first, 4 in the second
    assert program_yellow_s(programs, durations, 1) == 3.0  # the wrap-around yellow of link 1
    assert program_yellow_s(programs, durations, 2) is None  # never yellow
    assert program_yellow_s([["Gr", "yr"]], [[10.0]], 0) is None  # durations that do not match


def test_the_scenes_groups_know_their_yellow():
    yellows = {g.id: g.yellow_s for g in HDMap.from_scene(load_scene("arterial")).groups.values()}
    assert set(yellows.values()) == {3.0, 4.0}  # 4 s on the 70 km/h arterial, 3 s on the side streets
    assert {g.yellow_s for g in HDMap.from_scene(load_scene("cross4")).groups.values()} == {3.0}
