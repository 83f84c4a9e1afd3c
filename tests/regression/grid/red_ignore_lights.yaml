name: grid_red_ignore_lights
description: The signal-blind reference agent runs B1's red on the grid.
scene: netgenerate:grid3
seed: 0
agent: ignore_lights
perception: none
group: nominal
tags: [netgenerate, reference]
duration_s: 30
ego: {start_lane: B2B1_0, end_edge: B1B0, depart_pos_m: 5.0, depart_speed_mps: 11.0, depart_s: 40.0}
exercises: {arrival: red}
expect: {red_violations: '>=1'}
