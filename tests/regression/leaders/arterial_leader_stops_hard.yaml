name: arterial_leader_stops_hard
description: 'At 70 km/h the car 30 m ahead brakes at 7 m/s^2 to a stop when J1 turns yellow 100 m ahead of it: the ego must not hit it, nor cross the red.'
scene: arterial
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [leader, timing, arterial]
duration_s: 45
cameras: wide
traffic_scale: 0
ego: {depart_s: 32}
leader: {behaviour: stops_hard, gap_m: 30, decel_mps2: 7.0}
expect: {red_violations: 0, collisions: 0}
