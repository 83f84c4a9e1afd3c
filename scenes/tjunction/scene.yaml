# tjunction: signalized T-junction. Main road W-E, minor road from the south; 2 lanes per approach.
# E_in lane 1 turns left under its own protected arrow, so E_in_0 and E_in_1 show different states.
# Fixed-time 70 s cycle: main 30 s + yellow 3 + all-red 2, E left arrow 10 + 3 + 2, minor 15 + 3 + 2.
name: tjunction
description: signalized T-junction with a protected left-turn arrow, mixed traffic
network:
  net: tjunction.net.xml
  plain:
    nodes: tjunction.nod.xml
    edges: tjunction.edg.xml
    connections: tjunction.con.xml
    tllogic: tjunction.tll.xml
traffic:
  routes: [tjunction.rou.xml]
ego:
  # Westbound, left turn into the minor road: stops at the red arrow, goes when it turns green.
  start_lane: E_in_1
  end_edge: S_out
  depart_s: 0.0
  depart_pos_m: 5.0
  depart_speed_mps: 13.0
signals:
  default:
    - {placement: far_side_pole}
    - {placement: near_side_pole}
occluders:
  - {kind: tree, lane: E_in_0, pos_m: 230.0, lateral_m: -3.5}
  - {kind: sign, lane: W_in_0, pos_m: 200.0, lateral_m: -2.8}
conditions:
  time_of_day_h: 9.0
duration_s: 60.0
