# arterial: a 70 km/h arterial W-E with two signalized 4-arm intersections J1, J2, 600 m apart, for
# recognising far traffic lights: the outer arterial approaches are 560 m long (about 550 m to the
# stop line), so the ego sees J1 from more than 500 m. Arterial 2 lanes per direction at 70 km/h
# (19.44 m/s), cross streets 1 lane at 50 km/h and 175 m long; 3.5 m lanes.
# Each junction: fixed-time 90 s, arterial 55 s + yellow 4 + all-red 2, cross 24 s + 3 + 2.
# Yellow y = t_r + v / (2 a) with t_r = 1 s, a = 3 m/s^2: 1 + 19.44 / 6 = 4.2 s -> 4 s on the
# arterial (1 + 13.89 / 6 = 3.3 s -> 3 s on the cross streets).
# Offsets 0 and 31 s give an eastbound green wave at 70 km/h: 600 m / 19.44 m/s = 30.9 s.
# Mixed traffic: 360 veh/h per arterial direction (about 17 % trucks), 100 veh/h per cross approach.
name: arterial
description: 70 km/h arterial with two signals 600 m apart and 550 m approaches (far lights), mixed traffic with trucks
network:
  net: arterial.net.xml
  plain:
    nodes: arterial.nod.xml
    edges: arterial.edg.xml
    connections: arterial.con.xml
    tllogic: arterial.tll.xml
traffic:
  routes: [arterial.rou.xml]
ego:
  # Eastbound from 545 m before J1 at 19 m/s. Departing at 40 s it meets J1's yellow (55 s) about
  # 270 m out and stops for the red (59..90 s) behind the queue; from J1's green it
  # rides the green wave through J2 (green 121..176 s) to the east end.
  start_lane: W_J1_0
  end_edge: J2_E
  depart_s: 40.0
  depart_pos_m: 5.0
  depart_speed_mps: 19.0
signals:
  default:
    - {placement: mast_arm}
    - {placement: far_side_pole}
occluders:
  # A truck parked at the kerb about 200 m before J1, and a tree before J2: both hide the
  # far-side pole heads for a stretch of the approach.
  - {kind: parked_truck, lane: W_J1_0, pos_m: 350.0, lateral_m: -3.2}
  - {kind: tree, lane: J1_J2_0, pos_m: 420.0, lateral_m: -3.8}
conditions:
  time_of_day_h: 16.0
duration_s: 120.0
