name: tjunction_red_glare
description: tjunction red arrival (E_in_0) into a low sun.
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: lighting
tags: [glare]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 25.0}
conditions: {preset: glare}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
