"""Build an :class:`~tlsim.hdmap.map.HDMap` from any SUMO ``.net.xml`` (sumolib, no simulation).

Signal heads are placed by convention from the geometry (see :func:`place_heads`),
one or more per (approach, signal group), as the scene's ``signals`` section asks.
"""

from __future__ import annotations

import gzip
import math
import xml.etree.ElementTree as ET
import xml.sax
from collections import defaultdict
from dataclasses import replace
from pathlib import Path
from typing import Iterable, Optional, Sequence

import numpy as np

from tlsim.errors import NetworkError
from tlsim.hdmap.model import Junction, Lane, Link, MapIndex, SignalGroup, SignalHead, StopLine
from tlsim.scenes.schema import HeadPlacement, SignalsSpec
from tlsim.signals import SignalState

#: Height of a head's centre above the road [m] when the scene does not say.
DEFAULT_HEIGHT_M = {"far_side_pole": 3.0, "near_side_pole": 3.0, "mast_arm": 6.0}
#: Lateral distance of a pole from the kerb-side lane edge [m].
POLE_OFFSET_M = 1.0
#: Lateral spacing of several heads on one pole [m].
HEAD_SPACING_M = 0.5
#: How far past the junction's far edge far-side heads stand [m].
FAR_SIDE_MARGIN_M = 1.5


def read_net(net_file: Path):
    """Parse a network with sumolib; every failure is a :class:`NetworkError`."""
    import sumolib  # lazy: sumolib costs 0.15 s to import; only building a map from a network needs it

    net_file = Path(net_file)
    if not net_file.is_file():
        raise NetworkError(
            f"network {net_file} does not exist",
            "check the path, or rebuild the scene with `python -m tlsim.scenes build NAME`",
        )
    try:
        return sumolib.net.readNet(str(net_file), withInternal=True, withPrograms=True, withConnections=True)
    except xml.sax.SAXParseException as err:
        raise NetworkError(
            f"{net_file}: malformed XML at line {err.getLineNumber()} ({err.getMessage()})",
            "fix the XML, or rebuild the network with netconvert",
        ) from None
    except Exception as err:  # sumolib raises assorted errors on files that are not networks
        _raise_if_malformed(net_file)
        raise NetworkError(
            f"{net_file}: not a readable SUMO network ({type(err).__name__}: {err})",
            "pass a .net.xml built by netconvert",
        ) from None


def _raise_if_malformed(path: Path) -> None:
    """Raise a NetworkError naming the line if ``path`` is not well-formed XML."""
    opener = gzip.open if path.name.endswith(".gz") else open
    try:
        with opener(path, "rb") as fh:
            xml.sax.parse(fh, xml.sax.ContentHandler())
    except xml.sax.SAXParseException as err:
        raise NetworkError(
            f"{path}: malformed XML at line {err.getLineNumber()} ({err.getMessage()})",
            "fix the XML, or rebuild the network with netconvert",
        ) from None
    except (OSError, EOFError) as err:
        raise NetworkError(f"{path}: cannot read ({err})", "check that the file is a (gzipped) .net.xml") from None


def read_additional_programs(files: Iterable[Path]) -> dict[str, list[list[str]]]:
    """Phase state strings of ``<tlLogic>`` elements in SUMO additional files, per tls id."""
    out: dict[str, list[list[str]]] = defaultdict(list)
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as err:
            raise NetworkError(f"{path}: malformed XML ({err})", "fix the XML syntax of the additional file") from None
        except OSError as err:
            raise NetworkError(f"{path}: cannot read ({err.strerror})", "check the path") from None
        for logic in root.iter("tlLogic"):
            phases = [p.get("state", "") for p in logic.iter("phase")]
            if phases:
                out[logic.get("id", "")].append(phases)
    return out


def read_additional_durations(files: Iterable[Path]) -> dict[str, list[list[float]]]:
    """Phase durations [s] of ``<tlLogic>`` elements in SUMO additional files, per tls id, in the
    order of :func:`read_additional_programs` (call that first: it reports malformed files)."""
    out: dict[str, list[list[float]]] = defaultdict(list)
    for path in files:
        for logic in ET.parse(path).getroot().iter("tlLogic"):
            durations = [_duration(p.get("duration")) for p in logic.iter("phase")]
            if durations:
                out[logic.get("id", "")].append(durations)
    return out


def _duration(text: Optional[str]) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")  # SUMO would refuse it; no yellow time is taken from it


def build_lanes(net) -> dict[str, Lane]:
    lanes = {}
    for edge in net.getEdges(withInternal=True):
        internal = edge.getFunction() == "internal" or edge.getID().startswith(":")
        if edge.getFunction() in ("crossing", "walkingarea"):
            continue
        for lane in edge.getLanes():
            shape = np.asarray(lane.getShape(), dtype=float)[:, :2]
            if len(shape) < 2:
                shape = np.vstack([shape, shape + 1e-3])
            lanes[lane.getID()] = Lane(
                id=lane.getID(),
                edge_id=edge.getID(),
                index=lane.getIndex(),
                shape=shape,
                width_m=float(lane.getWidth()),
                length_m=float(lane.getLength()),
                speed_mps=float(lane.getSpeed()),
                allows_cars=bool(lane.allows("passenger")),
                internal=internal,
            )
    return lanes


def build_junctions(net) -> dict[str, Junction]:
    out = {}
    for node in net.getNodes():
        shape = np.asarray(node.getShape() or [node.getCoord()], dtype=float)[:, :2]
        x, y = node.getCoord()[:2]
        out[node.getID()] = Junction(node.getID(), node.getType(), (float(x), float(y)), shape)
    return out


def _signatures(programs: Sequence[Sequence[str]], n_links: int) -> list[tuple]:
    sig = []
    for i in range(n_links):
        sig.append(
            tuple(
                SignalState.from_sumo(ph[i]) if i < len(ph) else SignalState.UNKNOWN for prog in programs for ph in prog
            )
        )
    return sig


def build(
    net,
    lanes: dict[str, Lane],
    additional: dict[str, list[list[str]]],
    signals: SignalsSpec,
    additional_durations: Optional[dict[str, list[list[float]]]] = None,
):
    """Links, groups, heads and lookup tables of the network.

    ``additional_durations``: the phase durations of the ``additional`` programs [s], for the
    groups' yellow times (without them, those programs add no yellow time).

    Returns:
        ``(links, groups, heads, stop_lines, index)``.
    """
    index = _lane_index(net, lanes)
    links: list[Link] = []
    groups: dict[str, SignalGroup] = {}
    heads: list[SignalHead] = []
    stop_lines: dict[str, StopLine] = {}
    for tls in sorted(net.getTrafficLights(), key=lambda t: t.getID()):
        tls_id = tls.getID()
        for approach, ordered in _approach_groups(tls, lanes, additional):
            approach_groups = []
            programs = _programs(tls, additional)
            durations = _durations(tls, additional_durations or {})
            for k, members in enumerate(ordered):
                group = _signal_group(f"{tls_id}/{approach}/{k}", tls_id, approach, members, len(ordered), lanes)
                first = group.link_indices[0]
                group = replace(
                    group,
                    transitions=program_transitions(programs, first),
                    yellow_s=program_yellow_s(programs, durations, first),
                )
                groups[group.id] = group
                approach_groups.append(group)
                for link in _group_links(group, members):
                    links.append(link)
                    index.links_by_from_lane.setdefault(link.from_lane, []).append(link)
                    index.link_by_key.setdefault((tls_id, link.index), []).append(link)
                for lid in group.lanes:
                    if lid not in stop_lines:
                        stop_lines[lid] = _stop_line(lanes[lid])
            junction_shape = _junction_shape(net, approach)
            placements = _placements_for(signals, approach)
            for k, group in enumerate(approach_groups):
                for n, placement in enumerate(placements):
                    head = place_head(group, k, n, placement, lanes, index.edge_lanes[approach], junction_shape)
                    heads.append(head)
                    index.heads_by_group.setdefault(group.id, []).append(head)
    return links, groups, heads, stop_lines, index


def _lane_index(net, lanes: dict[str, Lane]) -> MapIndex:
    """A :class:`MapIndex` holding the lanes of each edge (by lane index) and each lane's outgoing connections."""
    index = MapIndex()
    for lane in lanes.values():
        index.edge_lanes.setdefault(lane.edge_id, []).append(lane.id)
    for ids in index.edge_lanes.values():
        ids.sort(key=lambda lid: lanes[lid].index)

    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            if lane.getID() not in lanes:
                continue
            outs = []
            for conn in lane.getOutgoing():
                to_lane = conn.getToLane().getID()
                if to_lane not in lanes:
                    continue
                outs.append((to_lane, conn.getViaLaneID() or "", conn.getDirection(), conn.getTLSID() or ""))
            index.outgoing[lane.getID()] = outs
    return index


def _approach_groups(
    tls, lanes: dict[str, Lane], additional: dict[str, list[list[str]]]
) -> list[tuple[str, list[list[tuple]]]]:
    """``(approach edge, signal groups)`` of one traffic light, by approach edge id.

    A signal group is the list of ``(in_lane, out_lane, link_index)`` connections of one approach
    whose states agree in every phase of every program; an approach's groups are ordered right to
    left.
    """
    conns = [c for c in tls.getConnections()]  # (inLane, outLane, linkIndex)
    if not conns:
        return []
    programs = _programs(tls, additional)
    n_links = max(i for _, _, i in conns) + 1
    sig = _signatures(programs, n_links)
    by_approach: dict[str, dict[tuple, list[tuple]]] = defaultdict(lambda: defaultdict(list))
    for in_lane, out_lane, idx in conns:
        if in_lane.getID() not in lanes or out_lane.getID() not in lanes:
            continue
        if lanes[in_lane.getID()].internal:
            # The second half of an indirect turn (waiting inside the junction): it has no
            # stop line of its own and shares the link index of its entry connection.
            continue
        by_approach[in_lane.getEdge().getID()][sig[idx]].append((in_lane, out_lane, idx))
    # Order groups right to left (by their rightmost lane) so ids and pole stacking are stable.
    return [
        (approach, sorted(sig_groups.values(), key=lambda g: (min(c[0].getIndex() for c in g), min(c[2] for c in g))))
        for approach, sig_groups in sorted(by_approach.items())
    ]


def _programs(tls, additional: dict[str, list[list[str]]]) -> list[list[str]]:
    """Every program of ``tls`` (the net's and the additional files'), as lists of phase state strings."""
    programs = [[ph.state for ph in prog.getPhases()] for _, prog in sorted(tls.getPrograms().items())]
    return programs + additional.get(tls.getID(), [])


def _durations(tls, additional_durations: dict[str, list[list[float]]]) -> list[list[float]]:
    """Phase durations [s] aligned with :func:`_programs`."""
    net = [[float(ph.duration) for ph in prog.getPhases()] for _, prog in sorted(tls.getPrograms().items())]
    return net + additional_durations.get(tls.getID(), [])


def program_yellow_s(
    programs: Sequence[Sequence[str]], durations: Sequence[Sequence[float]], link_index: int
) -> Optional[float]:
    """The shortest YELLOW that link ``link_index`` shows in ``programs`` [s], consecutive yellow
    phases added up (cyclic), or ``None`` without one (or without durations)."""
    runs = []
    for prog, durs in zip(programs, durations):
        if len(durs) != len(prog) or not prog:
            continue
        yellow = [link_index < len(ph) and SignalState.from_sumo(ph[link_index]) == SignalState.YELLOW for ph in prog]
        if all(yellow) or not any(yellow):
            continue
        start = yellow.index(False)  # walk the cycle from a non-yellow phase: runs do not wrap
        run = 0.0
        for i in range(1, len(prog) + 1):
            j = (start + i) % len(prog)
            if yellow[j]:
                run += durs[j]
            elif run:
                runs.append(run)
                run = 0.0
    finite = [r for r in runs if r == r and r > 0]  # NaN durations drop out
    return min(finite) if finite else None


def program_transitions(programs: Sequence[Sequence[str]], link_index: int) -> frozenset:
    """The ``(from, to)`` state changes of link ``link_index`` over ``programs`` (cyclic, each program on its own)."""
    out = set()
    for prog in programs:
        states = [SignalState.from_sumo(ph[link_index]) if link_index < len(ph) else SignalState.UNKNOWN for ph in prog]
        for a, b in zip(states, states[1:] + states[:1]):
            if a != b:
                out.add((a, b))
    return frozenset(out)


def _signal_group(
    gid: str, tls_id: str, approach: str, members: list[tuple], n_groups: int, lanes: dict[str, Lane]
) -> SignalGroup:
    """The group of ``members``; it has arrow lamps when its approach has several groups and it only turns."""
    indices = tuple(sorted({c[2] for c in members}))
    glanes = tuple(sorted({c[0].getID() for c in members}, key=lambda lid: lanes[lid].index))
    dirs = {_direction(c[0], c[1]) for c in members}
    arrow = "none"
    if n_groups > 1 and dirs and dirs <= {"l", "L"}:
        arrow = "left"
    elif n_groups > 1 and dirs and dirs <= {"r", "R"}:
        arrow = "right"
    return SignalGroup(gid, tls_id, approach, indices, glanes, arrow)


def _group_links(group: SignalGroup, members: list[tuple]) -> list[Link]:
    links = []
    for in_lane, out_lane, idx in members:
        conn = in_lane.getConnection(out_lane)
        via = conn.getViaLaneID() if conn is not None else ""
        links.append(
            Link(
                group.tls_id, idx, in_lane.getID(), out_lane.getID(), via or "", _direction(in_lane, out_lane), group.id
            )
        )
    return links


def _direction(in_lane, out_lane) -> str:
    conn = in_lane.getConnection(out_lane)
    return conn.getDirection() if conn is not None else "s"


def _placements_for(signals: SignalsSpec, approach: str) -> tuple[HeadPlacement, ...]:
    for item in signals.approaches:
        if item.edge == approach:
            return item.heads
    return signals.default


def _junction_shape(net, approach_edge: str) -> np.ndarray:
    node = net.getEdge(approach_edge).getToNode()
    shape = node.getShape()
    if shape and len(shape) >= 3:
        return np.asarray(shape, dtype=float)[:, :2]
    x, y = node.getCoord()[:2]
    return np.array([[x, y]])


def _stop_line(lane: Lane) -> StopLine:
    h = lane.heading_at_end()
    cx, cy = lane.shape[-1]
    nx, ny = -math.sin(h), math.cos(h)
    half = 0.5 * lane.width_m
    return StopLine(
        lane.id,
        (float(cx), float(cy)),
        (float(cx + nx * half), float(cy + ny * half)),
        (float(cx - nx * half), float(cy - ny * half)),
        h,
    )


def _ray_depth(origin: np.ndarray, direction: np.ndarray, polygon: np.ndarray) -> float:
    """Farthest distance [m] along the ray at which it crosses the polygon's outline (0 if none)."""
    if len(polygon) < 3:
        return 0.0
    best = 0.0
    pts = np.vstack([polygon, polygon[:1]])
    for a, b in zip(pts[:-1], pts[1:]):
        seg = b - a
        denom = direction[0] * (-seg[1]) - direction[1] * (-seg[0])
        if abs(denom) < 1e-12:
            continue
        rhs = a - origin
        t = (rhs[0] * (-seg[1]) - rhs[1] * (-seg[0])) / denom
        u = (direction[0] * rhs[1] - direction[1] * rhs[0]) / denom
        if t > 0 and 0.0 <= u <= 1.0:
            best = max(best, float(t))
    return best


def place_head(
    group: SignalGroup,
    k: int,
    n: int,
    placement: HeadPlacement,
    lanes: dict[str, Lane],
    approach_lanes: list[str],
    junction_shape: np.ndarray,
) -> SignalHead:
    """Place one head of ``group`` by convention (right-hand traffic).

    - ``near_side_pole``: on a pole ``POLE_OFFSET_M`` right of the approach's kerb-side lane edge,
      at the stop line.
    - ``far_side_pole``: the same pole line, ``FAR_SIDE_MARGIN_M`` past the junction's far edge
      (measured along the approach heading through the group's lanes).
    - ``mast_arm``: over the centre of the group's lanes, at the far side, hung from a mast arm on
      the far-side pole.

    Heads of several groups on one pole sit ``HEAD_SPACING_M`` apart, right to left (``k``).
    All face the approaching traffic.
    """
    kerb = lanes[approach_lanes[0]]
    glanes = [lanes[lid] for lid in group.lanes]
    h = glanes[0].heading_at_end()
    fwd = np.array([math.cos(h), math.sin(h)])
    left = np.array([-fwd[1], fwd[0]])
    kerb_end = kerb.shape[-1]
    # Project each lane end on the stop-line normal so curved or staggered lanes still line up.
    right_edge = kerb_end - left * (0.5 * kerb.width_m)
    group_center = np.mean([ln.shape[-1] for ln in glanes], axis=0)
    depth = _ray_depth(group_center, fwd, junction_shape)
    if depth <= 0.0:
        depth = 2.0 * max(4.0, float(np.dot(np.mean(junction_shape, axis=0) - group_center, fwd)))
    depth = float(np.clip(depth, 3.0, 80.0))
    kind = placement.placement
    height = placement.height_m if placement.height_m is not None else DEFAULT_HEIGHT_M[kind]
    pole_near = right_edge - left * POLE_OFFSET_M
    pole_far = pole_near + fwd * (depth + FAR_SIDE_MARGIN_M)
    stack = left * (HEAD_SPACING_M * k)
    if kind == "near_side_pole":
        mount, xy = pole_near, pole_near + stack
    elif kind == "far_side_pole":
        mount, xy = pole_far, pole_far + stack
    else:
        mount = pole_far
        xy = group_center + fwd * (depth + FAR_SIDE_MARGIN_M)
    yaw = math.atan2(-fwd[1], -fwd[0])
    return SignalHead(
        id=f"{group.id}#{n}",
        group_id=group.id,
        tls_id=group.tls_id,
        link_index=group.link_indices[0],
        position=(float(xy[0]), float(xy[1]), float(height)),
        yaw_rad=yaw,
        placement=kind,
        mount=(float(mount[0]), float(mount[1])),
        arrow=group.arrow,
    )
