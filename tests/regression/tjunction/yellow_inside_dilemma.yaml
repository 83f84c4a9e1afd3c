name: tjunction_yellow_inside_dilemma
description: 'E_in_0 straight; yellow onset at t=30 s inside the dilemma zone: goes legally. (Departs at 10.2 s since v0.4: the first GREEN, seen 100 m out, is confirmed later and the ego arrives slower.)'
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing, yellow]
duration_s: 25
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 10.2}
exercises: {arrival: yellow_inside_dilemma}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0}
