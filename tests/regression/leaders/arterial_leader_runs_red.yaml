name: arterial_leader_runs_red
description: 'At 70 km/h a car 30 m ahead runs the red at J1 (SUMO speed mode 7); the ego, 547 m out at 19 m/s, meets the yellow 200 m out and must stop, not follow it.'
scene: arterial
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [leader, timing, arterial]
duration_s: 45
cameras: wide
traffic_scale: 0
ego: {depart_s: 44}
leader: {behaviour: runs_red, gap_m: 30}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, collisions: 0, stopped_correctly: '>=1'}
