name: tjunction_yellow_outside_dilemma
description: 'E_in_0 straight; yellow onset at t=30 s about 80 m out: stops.'
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing, yellow]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 15.2}
exercises: {arrival: yellow_outside_dilemma}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
