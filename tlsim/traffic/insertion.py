"""Putting the ego and its scripted leader into a running simulation (libsumo or TraCI, as ``api``)."""

from __future__ import annotations

from tlsim.errors import SceneError
from tlsim.scenes.schema import EgoRoute
from tlsim.traffic.leader import Leader, LeaderSpec

EGO_ID = "ego"
EGO_TYPE = "tlsim_ego"
EGO_ROUTE = "tlsim_ego_route"


def insert_ego(ls, spec: EgoRoute, net_name: str) -> list[str]:
    """Add the ego (type, route, vehicle) to the simulation ``ls``; returns its route's edge ids."""
    lanes = set(ls.lane.getIDList())
    if spec.start_lane not in lanes:
        raise SceneError(
            f"ego.start_lane '{spec.start_lane}' is not a lane of {net_name}",
            "use a lane id such as EDGE_0 from the network",
        )
    start_edge = ls.lane.getEdgeID(spec.start_lane)
    waypoints = [start_edge, *spec.via_edges, spec.end_edge]
    edges_all = set(ls.edge.getIDList())
    for e in waypoints:
        if e not in edges_all:
            raise SceneError(f"ego route edge '{e}' is not in {net_name}", "use edge ids from the network")
    # A passenger car of the ego's size; some networks redefine DEFAULT_VEHTYPE (e.g. as a bicycle).
    vt = ls.vehicletype
    vt.copy("DEFAULT_VEHTYPE", EGO_TYPE)
    vt.setVehicleClass(EGO_TYPE, "passenger")
    vt.setShapeClass(EGO_TYPE, "passenger")
    vt.setLength(EGO_TYPE, spec.dims.length_m)
    vt.setWidth(EGO_TYPE, spec.dims.width_m)
    vt.setHeight(EGO_TYPE, spec.dims.height_m)
    vt.setMaxSpeed(EGO_TYPE, 55.0)
    vt.setAccel(EGO_TYPE, 3.0)
    vt.setDecel(EGO_TYPE, 6.0)
    vt.setEmergencyDecel(EGO_TYPE, 9.0)
    vt.setMinGap(EGO_TYPE, 2.0)
    vt.setColor(EGO_TYPE, (30, 90, 200, 255))
    route: list[str] = [start_edge]
    for a, b in zip(waypoints, waypoints[1:]):
        found = ls.simulation.findRoute(a, b, vType=EGO_TYPE)
        if not found.edges:
            raise SceneError(
                f"no route for the ego from edge '{a}' to '{b}'", "pick an end_edge reachable from start_lane"
            )
        route.extend(found.edges[1:])
    if spec.depart_pos_m > ls.lane.getLength(spec.start_lane):
        raise SceneError(
            f"ego.depart_pos_m {spec.depart_pos_m} is beyond the end of lane {spec.start_lane}",
            "use a smaller depart_pos_m",
        )
    ls.route.add(EGO_ROUTE, route)
    lane_index = spec.start_lane.rpartition("_")[2]
    ls.vehicle.add(
        EGO_ID,
        EGO_ROUTE,
        typeID=EGO_TYPE,
        depart=repr(spec.depart_s),
        departLane=lane_index,
        departPos=repr(spec.depart_pos_m),
        departSpeed=repr(spec.depart_speed_mps),
    )
    return route


def insert_leader(api, leader: LeaderSpec, spec: EgoRoute) -> Leader:
    """Add the scripted leader ahead of the ego (its route already added); errors name the fix."""
    length = api.lane.getLength(spec.start_lane)
    front = spec.depart_pos_m + leader.gap_m + leader.length_m
    if front > length:
        raise SceneError(
            f"the leader would depart {front:.0f} m along lane {spec.start_lane}, which is {length:.0f} m long",
            "use a smaller leader gap_m or an earlier ego.depart_pos_m",
        )
    out = Leader(leader)
    lane_index = spec.start_lane.rpartition("_")[2]
    out.insert(api, EGO_ROUTE, lane_index, spec.depart_s, spec.depart_pos_m, spec.depart_speed_mps)
    return out
