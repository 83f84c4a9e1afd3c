name: vitlr3_tjunction_truck_hides_far_side
description: 'Matrix: vitlr3 (int8) on tjunction_truck_hides_far_side.'
scene: tjunction
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: occlusion
tags: [vitlr, matrix]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 25.0}
extra_routes: [../tjunction/truck_ahead.rou.xml]
exercises: {arrival: red, occluded_head: true}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
