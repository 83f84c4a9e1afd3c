name: tjunction_tree_hides_near_side
description: A kerbside tree before the stop line hides the near-side pole head on the approach; arrival at red.
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: occlusion
tags: [tree]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 25.0}
occluders:
- {kind: tree, lane: E_in_0, pos_m: 235.0, lateral_m: -3.6}
exercises: {arrival: red, occluded_head: true}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
