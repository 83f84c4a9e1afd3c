name: tjunction_truck_hides_far_side
description: A truck 25 m ahead of the ego on E_in_0 hides the far-side pole head; arrival at red.
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: occlusion
tags: [truck]
duration_s: 30
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 25.0}
extra_routes: [truck_ahead.rou.xml]
exercises: {arrival: red, occluded_head: true}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
