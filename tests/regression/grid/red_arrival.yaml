name: grid_red_arrival
description: 'netgenerate 3x3 grid, southbound at B1 during the EW phase: red.'
scene: netgenerate:grid3
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [netgenerate]
duration_s: 30
ego: {start_lane: B2B1_0, end_edge: B1B0, depart_pos_m: 5.0, depart_speed_mps: 11.0, depart_s: 40.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
