"""Every network with traffic lights that ships with SUMO (tools/game), plus a netgenerate grid.

For each: build the map, give every signalized connection a head, run 300 steps with traffic,
check that the heads show SUMO's link states, and that the map's next stop line for a
SUMO-driven ego matches ``getNextTLS``.
"""

import pytest

from tlsim import sumo_home
from tlsim.hdmap import HDMap, lane_position
from tlsim.hdmap.routes import auto_ego_route
from tlsim.hdmap.show import draw_map
from tlsim.scenes import load_scene
from tlsim.signals import SignalState
from tlsim.traffic import SessionConfig, TrafficSession

GAME_CONFIGS = ["cross", "square", "grid6", "corridor", "fkk_in", "bs3d", "DRT", "A10KW", "fokr_bs_demo"]


def _available():
    out = [
        pytest.param(str(sumo_home.game_dir() / f"{name}.sumocfg"), id=name)
        for name in GAME_CONFIGS
        if (sumo_home.game_dir() / f"{name}.sumocfg").is_file()
    ]
    return out + [pytest.param("netgenerate", id="netgenerate-grid")]


@pytest.mark.parametrize("source", _available())
def test_real_network(source, netgenerate_grid, tmp_path, monkeypatch):
    monkeypatch.setenv("TLSIM_CACHE", str(tmp_path))  # random traffic for the grid goes here
    scene = load_scene(netgenerate_grid if source == "netgenerate" else source)
    hdmap = HDMap.from_scene(scene)
    assert hdmap.links
    for link in hdmap.links:
        assert hdmap.heads_for_link(link.tls_id, link.index), f"no head for {link}"
        assert link.from_lane in hdmap.stop_lines
    assert draw_map(hdmap, tmp_path / "map.png").stat().st_size > 10_000
    ego = auto_ego_route(hdmap, seed=0)
    wrong_heads = agree = compared = seen_vehicles = 0
    with TrafficSession(scene, SessionConfig(seed=0, ego_control="sumo"), ego=ego) as s:
        for _ in range(300):
            s.step()
            seen_vehicles = max(seen_vehicles, s.vehicle_count())
            states = s.all_tls_states()
            for link in hdmap.links:
                truth = SignalState.from_sumo(states[link.tls_id][link.index])
                wrong_heads += sum(
                    h.state(states[h.tls_id]) != truth for h in hdmap.heads_for_link(link.tls_id, link.index)
                )
            ego_state = s.ego_state()
            nxt = s.ego_next_signals()
            if ego_state is None or not nxt or ego_state.lane_id not in hdmap.lanes:
                continue
            pos, _ = lane_position(hdmap.lanes[ego_state.lane_id], ego_state.x_m, ego_state.y_m)
            ns = hdmap.next_stop(ego_state.lane_id, pos, s.ego_route)
            assert ns is not None, f"map finds no stop line where SUMO reports {nxt[0]}"
            assert ns.link.tls_id == nxt[0].tls_id
            assert ns.distance_m == pytest.approx(nxt[0].distance_m, abs=2.0)
            # Upstream the lane at the stop line is still open; once on it, the link must match.
            if ego_state.lane_id == ns.lane_id:
                compared += 1
                agree += ns.link.index == nxt[0].link_index
        assert seen_vehicles > 0
    assert wrong_heads == 0
    assert agree == compared
