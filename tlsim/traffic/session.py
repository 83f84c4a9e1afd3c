"""One SUMO simulation: start, step, read signals and vehicles, drive the ego from outside.

This module and :mod:`tlsim.traffic.engines` (which starts them) are the only importers of libsumo
and traci in tlsim. Two engines run a session, with
the same API and the same results for the same command line:

* **libsumo** runs SUMO inside this process (the fastest: no socket), and allows one simulation
  per process. The first session of a process takes it.
* **TraCI** runs the ``sumo`` binary of eclipse-sumo as a child process and talks to it over a
  local socket, one labelled connection per session. Every later session while libsumo is taken
  runs here, so a training env and an evaluation env live in one process.

``SessionConfig.engine`` forces one (``auto`` chooses as above).
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass, replace
from typing import Literal, Optional

from tlsim.errors import TrafficError
from tlsim.scenes.loader import Scene
from tlsim.scenes.random_traffic import generate_random_traffic
from tlsim.scenes.schema import EgoRoute
from tlsim.seeding import sumo_seed
from tlsim.signals import SignalState, states_from_sumo
from tlsim.traffic import engines, insertion
from tlsim.traffic.insertion import EGO_ID, EGO_ROUTE, EGO_TYPE  # noqa: F401  (re-exported)
from tlsim.traffic.leader import LEADER_ID, Leader, LeaderSpec
from tlsim.traffic.types import NextSignal, VehicleState, sumo_angle_to_yaw, yaw_to_sumo_angle

#: Camera and control rate of tlsim: 15 Hz, the DTLD/NTLD frame rate. SUMO keeps time in
#: whole milliseconds, so the step it actually runs is 0.067 s (see ``step_length_s``).
DEFAULT_STEP_LENGTH_S = 1.0 / 15.0


#: The session holding libsumo in this process, if any.
_active: Optional["TrafficSession"] = None
#: libsumo was started before in this process: later sessions use ``load`` (see ``start``).
_started_once = False
_labels = itertools.count()


@dataclass(frozen=True)
class SessionConfig:
    """How a :class:`TrafficSession` runs SUMO.

    Attributes:
        seed: SUMO ``--seed``; the same seed gives the same trajectories.
        step_length_s: simulation step [s]; rounded by SUMO to whole milliseconds.
        traffic: load background traffic (the scene's routes, or random trips).
        ego_control: ``external`` (the ego is placed each step with :meth:`TrafficSession.move_ego`;
            SUMO traffic reacts to it) or ``sumo`` (SUMO drives the ego like any car).
        time_to_teleport_s: SUMO ``--time-to-teleport`` (-1 disables teleports).
        warnings: let SUMO print its warnings.
        extra_args: further SUMO command-line arguments.
        engine: ``auto`` (libsumo if no other session in this process holds it, else TraCI),
            ``libsumo`` (an error if it is taken) or ``traci``.
    """

    seed: int = 0
    step_length_s: float = DEFAULT_STEP_LENGTH_S
    traffic: bool = True
    ego_control: Literal["external", "sumo"] = "external"
    time_to_teleport_s: float = 300.0
    warnings: bool = False
    extra_args: tuple[str, ...] = ()
    engine: Literal["auto", "libsumo", "traci"] = "auto"


class TrafficSession:
    """A SUMO simulation of one scene, with an optional externally driven ego.

    Args:
        scene: the scene (network, routes, additional files).
        config: how to run SUMO.
        ego: the ego's route, or ``None`` for no ego.
        leader: a scripted vehicle ahead of the ego (:mod:`tlsim.traffic.leader`; needs ``ego``).

    Example:
        >>> with TrafficSession(load_scene("cross4"), SessionConfig(seed=1), ego=spec.ego) as s:
        ...     s.step()
    """

    def __init__(
        self,
        scene: Scene,
        config: SessionConfig = SessionConfig(),
        ego: Optional[EgoRoute] = None,
        leader: Optional[LeaderSpec] = None,
    ) -> None:
        self.scene = scene
        self.config = config
        self.ego_spec = ego
        self.leader_spec = leader
        self._leader: Optional[Leader] = None
        self._leader_in = False
        self._running = False
        self._known: dict[str, tuple] = {}
        self._type_dims: dict[str, tuple[float, float, float, str]] = {}
        self._ego_route: list[str] = []
        self._ego_seen = False
        self._ego_arrived = False
        self._move_pending = False
        self._per_step: dict = {}
        self._tls_cache: Optional[tuple[str, ...]] = None
        self._ego_min_gap: Optional[float] = None
        self._api = None
        self._consts = None
        self._label: Optional[str] = None

    # ------------------------------------------------------------------ lifecycle
    def command_line(self) -> list[str]:
        """The SUMO command line this session starts with."""
        cfg = self.config
        cmd = [
            "sumo",
            "-n",
            str(self.scene.net_file),
            "--step-length",
            repr(cfg.step_length_s),
            "--seed",
            str(sumo_seed(cfg.seed)),
            "--no-step-log",
            "true",
            "--time-to-teleport",
            repr(cfg.time_to_teleport_s),
            "--xml-validation",
            "never",
            "--collision.action",
            "warn",
        ]
        if not cfg.warnings:
            cmd += ["--no-warnings", "true"]
        additional = [str(a) for a in self.scene.additional_files]
        routes: list[str] = []
        if cfg.traffic:
            if self.scene.route_files:
                routes = [str(r) for r in self.scene.route_files]
            else:
                trips, vtypes = generate_random_traffic(self.scene.net_file, self.scene.spec.traffic.random, cfg.seed)
                additional.insert(0, str(vtypes))
                routes = [str(trips)]
            if self.scene.spec.traffic.scale != 1.0:
                cmd += ["--scale", repr(self.scene.spec.traffic.scale)]
        if additional:
            cmd += ["-a", ",".join(additional)]
        if routes:
            cmd += ["-r", ",".join(routes)]
        return cmd + list(cfg.extra_args)

    def start(self) -> "TrafficSession":
        """Start SUMO on libsumo or TraCI (see the module docstring).

        Raises :class:`TrafficError` if ``engine="libsumo"`` is asked for while another session
        holds it, and :class:`NetworkError` naming SUMO's own complaint when SUMO cannot start.
        """
        global _active, _started_once
        if self._running:
            return self
        engine = self.config.engine
        if engine not in ("auto", "libsumo", "traci"):
            raise TrafficError(f"SessionConfig.engine {engine!r} is unknown", "use 'auto', 'libsumo' or 'traci'")
        if engine == "libsumo" and _active is not None:
            raise TrafficError(
                "another SUMO session holds libsumo in this process (libsumo allows one)",
                "close() it first, or use engine='auto' or 'traci' for the second session",
            )
        use_libsumo = engine == "libsumo" or (engine == "auto" and _active is None)
        cmd = self.command_line()
        try:
            if use_libsumo:
                ls = engines.libsumo()
                # A second ``start`` after ``close`` can leave SUMO's option table half reset (seen after
                # an episode with a collision: "This is not a string vector-option", then a segfault);
                # ``load`` re-initialises it properly.
                if _started_once:
                    ls.load(cmd[1:])
                else:
                    ls.start(cmd)
                _started_once = True
                self._api, self._consts, self._label = ls, ls, None
            else:
                self._api, self._consts = engines.start_traci(cmd)
                self._label = f"tlsim-{os.getpid()}-{next(_labels)}"
        except Exception as err:  # libsumo and traci raise their own exception types
            raise engines.start_error(self.scene.name, cmd, err) from None
        if use_libsumo:
            _active = self
        self._running = True
        self._known.clear()
        self._per_step.clear()
        self._tls_cache = self._ego_min_gap = None
        c = self._consts
        self._sub_vars = (c.VAR_POSITION3D, c.VAR_ANGLE, c.VAR_SPEED, c.VAR_LANE_ID)
        self._ego_seen = False
        self._ego_arrived = False
        if self.ego_spec is not None:
            try:
                self._insert_ego(self.ego_spec)
                self._insert_leader(self.ego_spec)
            except BaseException:
                self.close()
                raise
        return self

    def _track_leader(self, departed, arrived) -> None:
        was_seen = self._leader.seen
        self._leader_in = (self._leader_in or LEADER_ID in departed) and LEADER_ID not in arrived
        if not was_seen and not self._leader_in and self.time_s > self.ego_spec.depart_s + 0.5:
            raise TrafficError(
                f"the leader could not depart {self.leader_spec.gap_m:g} m ahead of the ego at t={self.ego_spec.depart_s}s "
                "(SUMO refused it: the gap is shorter than the ego's safe following distance at its departure speed)",
                "raise leader.gap_m (about depart speed x 1 s + 3 m)",
            )
        self._leader.update(self._api, self._leader_in)

    def _insert_leader(self, spec: EgoRoute) -> None:
        self._leader_in = False
        self._leader = None if self.leader_spec is None else insertion.insert_leader(self._api, self.leader_spec, spec)

    @property
    def engine(self) -> Optional[str]:
        """``libsumo`` or ``traci`` while running, else ``None``."""
        if not self._running:
            return None
        return "libsumo" if self._label is None else "traci"

    def close(self) -> None:
        """Stop SUMO; safe to call twice."""
        global _active
        if not self._running:
            return
        try:
            if self._move_pending:
                # Closing with a moveToXY still queued corrupts libsumo: the next start or load in
                # this process fails ("This is not a string vector-option") or segfaults. Let it run.
                try:
                    self._api.simulationStep()
                except Exception:
                    pass
                self._move_pending = False
            self._api.close()
        finally:
            self._running = False
            if _active is self:
                _active = None

    def restart(self, seed: Optional[int] = None) -> "TrafficSession":
        """Close and start again from time 0, optionally with a new seed (env resets use this)."""
        self.close()
        if seed is not None:
            self.config = replace(self.config, seed=int(seed))
        return self.start()

    def __enter__(self) -> "TrafficSession":
        return self.start()

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def running(self) -> bool:
        return self._running

    # ------------------------------------------------------------------ time
    @property
    def time_s(self) -> float:
        """Current simulation time [s]."""
        self._require_running()
        # Time and the ego's presence change only with a step: read once per step (over TraCI
        # each read is a socket round trip).
        if "t" not in self._per_step:
            self._per_step["t"] = self._api.simulation.getTime()
        return self._per_step["t"]

    @property
    def step_length_s(self) -> float:
        """The step SUMO actually runs [s] (the requested one rounded to milliseconds)."""
        self._require_running()
        return self._api.simulation.getDeltaT()

    def step(self) -> float:
        """Advance one step; returns the new time [s]. SUMO errors become :class:`TrafficError`."""
        self._require_running()
        ls = self._api
        self._per_step.clear()
        try:
            ls.simulationStep()
            self._move_pending = False
        except Exception as err:
            raise TrafficError(
                f"SUMO step failed at t={self.time_s:.2f}s: {engines.first_line(err)}",
                "restart the session (reset the env)",
            ) from None
        # One subscription per vehicle: all states then come back in a single call per step.
        departed = ls.simulation.getDepartedIDList()
        for vid in departed:
            ls.vehicle.subscribe(vid, self._sub_vars)
        arrived = ls.simulation.getArrivedIDList()
        for vid in arrived:
            self._known.pop(vid, None)
            if vid == EGO_ID:
                self._ego_arrived = True
        if self._leader is not None:
            self._track_leader(departed, arrived)
        if self.ego_spec is not None and not self._ego_seen:
            if EGO_ID in ls.vehicle.getIDList():
                self._ego_seen = True
                self._configure_ego()
            elif self.time_s > self.ego_spec.depart_s + 1.0 and EGO_ID not in ls.simulation.getPendingVehicles():
                raise TrafficError(
                    f"the ego could not depart on lane {self.ego_spec.start_lane} at t={self.ego_spec.depart_s}s "
                    "(SUMO dropped it, e.g. its depart speed exceeds what the lanes ahead allow)",
                    "lower ego.depart_speed_mps or move ego.depart_pos_m",
                )
        return self.time_s

    # ------------------------------------------------------------------ signals
    def tls_ids(self) -> list[str]:
        """Ids of all traffic lights."""
        self._require_running()
        return list(self._tls_id_list())

    def tls_state_string(self, tls_id: str) -> str:
        """SUMO's state string of ``tls_id``: one character per link index."""
        self._require_running()
        return self._api.trafficlight.getRedYellowGreenState(tls_id)

    def link_states(self, tls_id: str) -> list[SignalState]:
        """State per link index of ``tls_id``."""
        return states_from_sumo(self.tls_state_string(tls_id))

    def link_state(self, tls_id: str, link_index: int) -> SignalState:
        """State of one link of ``tls_id``."""
        return SignalState.from_sumo(self.tls_state_string(tls_id)[link_index])

    def all_tls_states(self) -> dict[str, str]:
        """State strings of every traffic light, keyed by id."""
        self._require_running()
        tl = self._api.trafficlight
        return {t: tl.getRedYellowGreenState(t) for t in self._tls_id_list()}

    def _tls_id_list(self) -> tuple[str, ...]:
        # A network's traffic lights do not change during a run.
        if self._tls_cache is None:
            self._tls_cache = tuple(self._api.trafficlight.getIDList())
        return self._tls_cache

    def set_signal_state(self, tls_id: str, state: str) -> None:
        """Force ``tls_id`` to show ``state`` (one SUMO character per link) until its program is set again.

        Used for signal outages (``O`` everywhere) and night blinking (``o``).
        """
        self._require_running()
        n = len(self.tls_state_string(tls_id))
        if len(state) != n:
            raise TrafficError(
                f"set_signal_state: {tls_id} has {n} links, got a {len(state)}-character state", f"pass {n} characters"
            )
        self._api.trafficlight.setRedYellowGreenState(tls_id, state)

    def controlled_links(self, tls_id: str) -> list[list[tuple[str, str, str]]]:
        """Per link index, the (from lane, to lane, via internal lane) triples it controls."""
        self._require_running()
        return [[tuple(c) for c in link] for link in self._api.trafficlight.getControlledLinks(tls_id)]

    # ------------------------------------------------------------------ vehicles
    def vehicles(self, include_ego: bool = False) -> list[VehicleState]:
        """Every vehicle in the network now, sorted by id (the ego only if ``include_ego``)."""
        self._require_running()
        veh = self._api.vehicle
        pos_k, ang_k, spd_k, lane_k = self._sub_vars
        results = veh.getAllSubscriptionResults()
        out = []
        for vid in sorted(results):
            if vid == EGO_ID and not include_ego:
                continue
            r = results[vid]
            if pos_k not in r:
                continue
            info = self._static_info(veh, vid)
            type_id, (length, width, height, vclass), color = info
            x, y, z = r[pos_k]
            out.append(
                VehicleState(
                    id=vid,
                    type_id=type_id,
                    vclass=vclass,
                    x_m=x,
                    y_m=y,
                    z_m=z,
                    yaw_rad=sumo_angle_to_yaw(r[ang_k]),
                    speed_mps=r[spd_k],
                    length_m=length,
                    width_m=width,
                    height_m=height,
                    lane_id=r[lane_k],
                    color=color,
                )
            )
        return out

    def _static_info(self, veh, vid: str):
        info = self._known.get(vid)
        if info is None:
            type_id = veh.getTypeID(vid)
            dims = self._type_dims.get(type_id)
            if dims is None:
                vt = self._api.vehicletype
                dims = (vt.getLength(type_id), vt.getWidth(type_id), vt.getHeight(type_id), vt.getVehicleClass(type_id))
                self._type_dims[type_id] = dims
            color = tuple(int(c) for c in self._api.vehicletype.getColor(type_id))
            info = (type_id, dims, color)
            self._known[vid] = info
        return info

    def _vehicle_state(self, veh, vid: str) -> VehicleState:
        type_id, (length, width, height, vclass), color = self._static_info(veh, vid)
        x, y, z = veh.getPosition3D(vid)
        return VehicleState(
            id=vid,
            type_id=type_id,
            vclass=vclass,
            x_m=x,
            y_m=y,
            z_m=z,
            yaw_rad=sumo_angle_to_yaw(veh.getAngle(vid)),
            speed_mps=veh.getSpeed(vid),
            length_m=length,
            width_m=width,
            height_m=height,
            lane_id=veh.getLaneID(vid),
            color=color,
        )

    def vehicle_count(self) -> int:
        """Vehicles in the network now (the ego included)."""
        self._require_running()
        return self._api.vehicle.getIDCount()

    # ------------------------------------------------------------------ ego
    @property
    def ego_route(self) -> list[str]:
        """Edge ids of the ego's route."""
        return list(self._ego_route)

    def ego_present(self) -> bool:
        """True while the ego is in the network (after insertion, before arrival)."""
        if not self._running:
            return False
        if not (self._ego_seen and not self._ego_arrived):
            return False
        if "present" not in self._per_step:
            self._per_step["present"] = EGO_ID in self._api.vehicle.getIDList()
        return self._per_step["present"]

    @property
    def ego_arrived(self) -> bool:
        """True once the ego reached the end of its route."""
        return self._ego_arrived

    def ego_state(self) -> Optional[VehicleState]:  # noqa: D401
        """The ego's state as SUMO holds it, or ``None`` when it is not in the network."""
        if not self.ego_present():
            return None
        return self._vehicle_state(self._api.vehicle, EGO_ID)

    def move_ego(self, x_m: float, y_m: float, yaw_rad: float, speed_mps: float, lane_id: str = "") -> None:
        """Place the ego's front bumper at (x, y) with heading ``yaw_rad`` for the next step.

        SUMO maps the pose onto the ego's route (``keepRoute=1``), so followers
        brake for it and signals see it. ``lane_id`` hints the lane when lanes overlap.
        """
        self._require_running()
        for name, value in (("x_m", x_m), ("y_m", y_m), ("yaw_rad", yaw_rad), ("speed_mps", speed_mps)):
            if not math.isfinite(value):
                raise TrafficError(f"move_ego: {name} is {value}", "pass finite numbers for the ego pose and speed")
        if not self.ego_present():
            raise TrafficError(
                "move_ego: the ego is not in the network (not yet departed or already arrived)",
                "check ego_present() before moving it",
            )
        veh = self._api.vehicle
        edge, lane_index = "", -1
        if lane_id and not lane_id.startswith(":"):
            edge, _, idx = lane_id.rpartition("_")
            lane_index = int(idx)
        try:
            veh.moveToXY(EGO_ID, edge, lane_index, float(x_m), float(y_m), yaw_to_sumo_angle(yaw_rad), 1)
            self._move_pending = True
            veh.setSpeed(EGO_ID, max(0.0, float(speed_mps)))
        except Exception as err:
            raise TrafficError(f"move_ego failed: {engines.first_line(err)}", "keep the ego near its route") from None

    def ego_leader(self, look_ahead_m: float = 150.0) -> Optional[tuple[str, float, float]]:
        """The vehicle ahead of the ego on its route: ``(id, bumper-to-bumper gap [m], speed [m/s])``, or ``None``."""
        if not self.ego_present():
            return None
        veh = self._api.vehicle
        found = veh.getLeader(EGO_ID, look_ahead_m)
        if not found or not found[0]:
            return None
        # SUMO reports the gap minus the follower's minGap; add it back for bumper to bumper.
        if self._ego_min_gap is None:
            self._ego_min_gap = float(veh.getMinGap(EGO_ID))
        gap = float(found[1]) + self._ego_min_gap
        # The leader's speed this step is in its subscription (no round trip over TraCI).
        sub = veh.getSubscriptionResults(found[0])
        speed = sub.get(self._sub_vars[2]) if sub else None
        return found[0], gap, float(veh.getSpeed(found[0]) if speed is None else speed)

    def ego_follower(self, look_back_m: float = 100.0) -> Optional[tuple[str, float, float]]:
        """The vehicle behind the ego on its lane: ``(id, gap [m], speed [m/s])``, or ``None``."""
        if not self.ego_present():
            return None
        veh = self._api.vehicle
        found = veh.getFollower(EGO_ID, look_back_m)
        if not found or not found[0]:
            return None
        return found[0], float(found[1]), float(veh.getSpeed(found[0]))

    def ego_collisions(self) -> list[str]:
        """Ids of the vehicles the ego collided with during the last step (SUMO's collision report)."""
        if not self._running:
            return []
        out = []
        for c in self._api.simulation.getCollisions():
            if c.collider == EGO_ID:
                out.append(c.victim)
            elif c.victim == EGO_ID:
                out.append(c.collider)
        return out

    def ego_next_signals(self) -> list[NextSignal]:
        """Upcoming signals on the ego's route, nearest first (``vehicle.getNextTLS``)."""
        if not self.ego_present():
            return []
        return [
            NextSignal(tls, int(idx), float(dist), SignalState.from_sumo(state))
            for tls, idx, dist, state in self._api.vehicle.getNextTLS(EGO_ID)
        ]

    def _insert_ego(self, spec: EgoRoute) -> None:
        self._ego_route = insertion.insert_ego(self._api, spec, self.scene.net_file.name)

    def _configure_ego(self) -> None:
        if self.config.ego_control == "external":
            veh = self._api.vehicle
            # Speed mode 0: SUMO applies the speed we set without its own safety checks,
            # so a planner can run a red light and be scored for it.
            veh.setSpeedMode(EGO_ID, 0)
            veh.setLaneChangeMode(EGO_ID, 0)

    def _require_running(self) -> None:
        if not self._running:
            raise TrafficError("the SUMO session is not running", "call start() first (or use it as a context manager)")


def is_sumo_error(err: BaseException) -> bool:
    """True for libsumo's and traci's own exception types (TraCIException, FatalTraCIError)."""
    module = type(err).__module__
    return module.startswith("libsumo") or module.startswith("traci")
