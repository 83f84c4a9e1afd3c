name: vitlr1_tjunction_red_arrival
description: 'Matrix: vitlr1 (int8) on tjunction_red_arrival.'
scene: tjunction
seed: 0
agent: stop_line
perception: vitlr1
backend: int8
group: nominal
tags: [vitlr, matrix]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 25.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
