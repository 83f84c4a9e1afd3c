"""Render short driving clips: SUMO traffic, an ego approaching a signal, camera frames + ground truth.

Shared by the dataset writer and the contact sheet. The ego drives with the oracle route
driver (it stops for red by the true state), so clips contain approaches, stops and starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Iterator, Literal, Optional

from tlsim.ego.driver import OracleRouteDriver
from tlsim.ego.path import RoutePath
from tlsim.errors import TrafficError
from tlsim.hdmap.map import HDMap, lane_position
from tlsim.render.camera import Camera, Pose
from tlsim.render.multicam import RigRenderer
from tlsim.render.renderer import Frame, Renderer
from tlsim.render.rig import Rig
from tlsim.scenes.loader import Scene
from tlsim.scenes.schema import Conditions, EgoRoute, Occluder
from tlsim.traffic.session import SessionConfig, TrafficSession

SignalMode = Literal["normal", "off", "blink"]


@dataclass(frozen=True)
class ClipSpec:
    """One clip to render.

    Attributes:
        seed: seeds SUMO, the world layout, LED phases, exposure and noise.
        ego: the ego's route; it departs at ``ego.depart_s`` (the traffic warm-up).
        conditions: sensing conditions.
        occluders: static occluders (the scene's, plus any added for this clip).
        frames: number of frames at the camera rate.
        skip_frames: frames to drive before recording (so the clip starts mid-approach).
        signal_mode: ``normal`` programs, ``off`` (all heads dark) or ``blink`` (yellow blinking).
        traffic_scale: SUMO demand scale.
    """

    seed: int
    ego: EgoRoute
    conditions: Conditions = field(default_factory=Conditions)
    occluders: tuple[Occluder, ...] = ()
    frames: int = 30
    skip_frames: int = 0
    signal_mode: SignalMode = "normal"
    traffic_scale: float = 1.0


@dataclass
class ClipFrame:
    """A rendered frame plus the ego's state and the relevant stop line.

    ``frame`` is the first camera's; ``views`` holds every camera's frame by name when the clip
    was rendered with a rig (else it is empty).
    """

    frame: Frame
    ego_speed_mps: float
    ego_xy: tuple[float, float]
    ego_yaw_rad: float
    stop_distance_m: Optional[float]
    views: dict = field(default_factory=dict)


def ego_camera_pose(x_front_m: float, y_front_m: float, yaw_rad: float, length_m: float) -> Pose:
    """Vehicle reference pose (footprint centre) from SUMO's front-bumper position."""
    half = 0.5 * length_m
    return Pose(x_front_m - half * math.cos(yaw_rad), y_front_m - half * math.sin(yaw_rad), 0.0, yaw_rad)


def render_clip(
    scene: Scene,
    hdmap: HDMap,
    spec: ClipSpec,
    renderer: str = "auto",
    camera: Optional[Camera] = None,
    max_wait_s: float = 30.0,
    rig: Optional[Rig] = None,
) -> Iterator[ClipFrame]:
    """Yield ``spec.frames`` frames of the ego approaching its next signal.

    With ``rig``, every camera of it renders each frame (:class:`~tlsim.render.multicam.RigRenderer`;
    ``camera`` is then unused).

    Raises:
        TrafficError: the ego could not depart, or SUMO failed.
    """
    scene = replace(scene, spec=replace(scene.spec, traffic=replace(scene.spec.traffic, scale=spec.traffic_scale)))
    cfg = SessionConfig(seed=spec.seed)
    with (
        TrafficSession(scene, cfg, ego=spec.ego) as session,
        _renderer(hdmap, spec, renderer, camera, rig) as rend,
    ):
        path = RoutePath(hdmap, hdmap.route_lane_path(spec.ego.start_lane, session.ego_route))
        driver = OracleRouteDriver(session, path)
        dt = session.step_length_s
        forced = {"off": "O", "blink": "o"}.get(spec.signal_mode)
        deadline = spec.ego.depart_s + max_wait_s
        while not session.ego_present():
            session.step()
            if session.time_s > deadline:
                raise TrafficError(
                    f"the ego did not depart within {max_wait_s:.0f} s", "choose another start lane or time"
                )
        if forced:
            for tls in session.tls_ids():
                session.set_signal_state(tls, forced * len(session.tls_state_string(tls)))
        produced = 0
        step = 0
        while produced < spec.frames:
            st = driver.step(dt)
            session.step()
            step += 1
            if session.ego_arrived or st is None:
                return
            if step <= spec.skip_frames:
                continue
            ego = session.ego_state()
            pose = ego_camera_pose(ego.x_m, ego.y_m, ego.yaw_rad, ego.length_m)
            stop = None
            if ego.lane_id in hdmap.lanes:
                pos, _ = lane_position(hdmap.lanes[ego.lane_id], ego.x_m, ego.y_m)
                stop = hdmap.next_stop(ego.lane_id, pos, session.ego_route)
            relevant = [h.id for h in stop.heads] if stop is not None else []
            rend.sync(session.vehicles(), around_xy=(ego.x_m, ego.y_m))
            shot = rend.capture(pose, session.time_s, session.all_tls_states(), ego.speed_mps, relevant)
            views = shot if rig is not None else {}
            frame = next(iter(shot.values())) if rig is not None else shot
            produced += 1
            yield ClipFrame(
                frame, ego.speed_mps, (ego.x_m, ego.y_m), ego.yaw_rad, None if stop is None else stop.distance_m, views
            )


def _renderer(hdmap: HDMap, spec: ClipSpec, renderer: str, camera: Optional[Camera], rig: Optional[Rig]):
    if rig is not None:
        return RigRenderer(hdmap, spec.conditions, spec.occluders, rig=rig, seed=spec.seed, renderer=renderer)
    return Renderer(hdmap, spec.conditions, spec.occluders, seed=spec.seed, renderer=renderer, camera=camera)
