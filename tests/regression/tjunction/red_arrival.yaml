name: tjunction_red_arrival
description: E_in_0 straight; arrives during the left-arrow phase, red for straight.
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 25.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
