# cross4: a 4-arm signalized intersection, 3 lanes per approach at 50 km/h.
# Lane 0 straight+right, lane 1 straight, lane 2 dedicated left with its own protected arrow.
# Fixed-time 100 s cycle: NS through 30 s, yellow 3 s, all-red 2 s, NS protected left 10 s,
# yellow 3 s, all-red 2 s, then the same for EW.
name: cross4
description: 4-arm signalized intersection, 3-lane approaches with protected lefts, mixed traffic
network:
  net: cross4.net.xml
  plain:
    nodes: cross4.nod.xml
    edges: cross4.edg.xml
    connections: cross4.con.xml
    tllogic: cross4.tll.xml
traffic:
  routes: [cross4.rou.xml]
ego:
  # Northbound on the straight lane; arrives during the NS protected-left phase (red for straight).
  start_lane: S_in_1
  end_edge: N_out
  depart_s: 20.0
  depart_pos_m: 5.0
  depart_speed_mps: 13.0
signals:
  # Every approach: a head on a mast arm over the lanes of each group, and a near-side pole head.
  default:
    - {placement: mast_arm}
    - {placement: near_side_pole}
occluders:
  - {kind: tree, lane: S_in_0, pos_m: 200.0, lateral_m: -3.5}
  - {kind: tree, lane: S_in_0, pos_m: 240.0, lateral_m: -3.5}
  - {kind: sign, lane: S_in_0, pos_m: 150.0, lateral_m: -2.8}
  - {kind: parked_truck, lane: E_in_0, pos_m: 220.0, lateral_m: -3.0}
conditions:
  time_of_day_h: 14.0
  exposure: {mode: random_walk, ev_mean: 0.0, ev_std: 0.4, tau_s: 4.0}
  led_flicker: {enabled: true, pwm_hz: 90.0, duty: 0.5}
duration_s: 100.0
