"""One headless episode: SUMO traffic with the ego driving its route, and what it met.

Stage 1 of the closed loop: the ego is driven by :class:`~tlsim.ego.driver.OracleRouteDriver`
(true signal states); rendering, perception and the judge plug in later.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Optional

from tlsim.ego.driver import OracleRouteDriver
from tlsim.ego.path import RoutePath
from tlsim.hdmap.map import HDMap
from tlsim.hdmap.routes import auto_ego_route
from tlsim.scenes.loader import Scene
from tlsim.scenes.schema import EgoRoute
from tlsim.traffic.session import SessionConfig, TrafficSession


@dataclass
class SignalEvent:
    """A change of the ego's next signal (new signal, or its state changed)."""

    t_s: float
    tls_id: str
    link_index: int
    distance_m: float
    state: str


@dataclass
class PassedSignal:
    """A stop line the ego crossed, with the true state when it crossed."""

    t_s: float
    tls_id: str
    link_index: int
    state: str
    speed_mps: float


@dataclass
class EpisodeSummary:
    scene: str
    seed: int
    duration_s: float
    ego_route: list[str]
    timeline: list[SignalEvent] = field(default_factory=list)
    passed: list[PassedSignal] = field(default_factory=list)
    trajectory: list[tuple[float, float, float, float]] = field(default_factory=list)  # t, x, y, v
    vehicles_mean: float = 0.0
    ego_arrived: bool = False

    def to_dict(self) -> dict:
        return asdict(self)


def resolve_ego(scene: Scene, hdmap: HDMap, seed: int) -> EgoRoute:
    """The scene's ego route, or a seeded automatic one for networks given by path."""
    return scene.spec.ego if scene.spec.ego is not None else auto_ego_route(hdmap, seed)


def run_episode(scene: Scene, seed: int = 0, duration_s: Optional[float] = None,
                step_length_s: Optional[float] = None, hdmap: Optional[HDMap] = None) -> EpisodeSummary:
    """Run one episode and record the ego's next signal over time and the signals it passed.

    Args:
        scene: the scene.
        seed: SUMO seed (and the automatic route choice).
        duration_s: simulated time after the ego departs [s]; default the scene's ``duration_s``.
        step_length_s: simulation step [s]; default 1/15 s.
        hdmap: a prebuilt map of the scene (built here if omitted).
    """
    hdmap = hdmap or HDMap.from_scene(scene)
    ego = resolve_ego(scene, hdmap, seed)
    duration = duration_s if duration_s is not None else scene.spec.duration_s
    cfg = SessionConfig(seed=seed) if step_length_s is None else SessionConfig(seed=seed, step_length_s=step_length_s)
    session = TrafficSession(scene, cfg, ego=ego)
    summary = EpisodeSummary(scene.name, seed, duration, [])
    with session:
        summary.ego_route = session.ego_route
        path = RoutePath(hdmap, hdmap.route_lane_path(ego.start_lane, session.ego_route))
        driver = OracleRouteDriver(session, path)
        dt = session.step_length_s
        end_t = ego.depart_s + duration
        last: Optional[tuple[str, int, str]] = None
        last_seen = None
        counts = []
        while session.time_s < end_t - 1e-9:
            st = driver.step(dt)
            session.step()
            counts.append(session.vehicle_count())
            if session.ego_arrived:
                summary.ego_arrived = True
                break
            if st is None:
                continue
            t = session.time_s
            ego_state = session.ego_state()
            if ego_state is not None:
                summary.trajectory.append((round(t, 3), round(ego_state.x_m, 3), round(ego_state.y_m, 3), round(ego_state.speed_mps, 3)))
            nxt = session.ego_next_signals()
            if last_seen is not None and (not nxt or (nxt[0].tls_id, nxt[0].link_index) != (last_seen.tls_id, last_seen.link_index)):
                summary.passed.append(PassedSignal(round(t, 3), last_seen.tls_id, last_seen.link_index, last_seen.state.name, round(st.v_mps, 2)))
            last_seen = nxt[0] if nxt else None
            if nxt:
                key = (nxt[0].tls_id, nxt[0].link_index, nxt[0].state.name)
                if key != last:
                    summary.timeline.append(SignalEvent(round(t, 3), *key[:2], round(nxt[0].distance_m, 2), key[2]))
                    last = key
        summary.vehicles_mean = sum(counts) / max(len(counts), 1)
    return summary


def format_summary(summary: EpisodeSummary) -> str:
    """Human-readable report of an episode."""
    lines = [f"scene {summary.scene}  seed {summary.seed}  route {' -> '.join(summary.ego_route)}",
             "next signal over time:"]
    for ev in summary.timeline:
        lines.append(f"  t={ev.t_s:7.2f}s  {ev.tls_id}:{ev.link_index:<3d} {ev.state:<10s} {ev.distance_m:7.1f} m ahead")
    lines.append("signals passed:")
    if not summary.passed:
        lines.append("  none")
    for p in summary.passed:
        lines.append(f"  t={p.t_s:7.2f}s  {p.tls_id}:{p.link_index:<3d} crossed on {p.state:<10s} at {p.speed_mps:5.2f} m/s")
    reds = sum(p.state in ("RED", "RED_YELLOW") for p in summary.passed)
    lines.append(f"red crossings: {reds}   vehicles (mean): {summary.vehicles_mean:.1f}   ego arrived: {summary.ego_arrived}")
    return "\n".join(lines)
