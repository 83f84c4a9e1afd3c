# corridor: an arterial W-E with three coordinated signalized intersections J1, J2, J3, 250 m apart.
# Arterial 2 lanes per direction, cross streets 1 lane. Each junction: fixed-time 60 s,
# arterial 35 s + yellow 3 + all-red 2, cross 15 s + 3 + 2; offsets 0, 18, 36 s give an
# eastbound green wave at 50 km/h.
name: corridor
description: arterial with three coordinated signals (eastbound green wave), mixed traffic
network:
  net: corridor.net.xml
  plain:
    nodes: corridor.nod.xml
    edges: corridor.edg.xml
    connections: corridor.con.xml
    tllogic: corridor.tll.xml
traffic:
  routes: [corridor.rou.xml]
ego:
  # Eastbound through J1, J2 and J3 on the green wave.
  start_lane: W_J1_0
  end_edge: J3_E
  depart_s: 0.0
  depart_pos_m: 5.0
  depart_speed_mps: 13.0
signals:
  default:
    - {placement: mast_arm}
    - {placement: far_side_pole}
occluders:
  - {kind: parked_truck, lane: J1_J2_0, pos_m: 120.0, lateral_m: -3.0}
  - {kind: tree, lane: J2_J3_0, pos_m: 180.0, lateral_m: -3.5}
conditions:
  time_of_day_h: 17.5
duration_s: 90.0
