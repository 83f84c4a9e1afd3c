# The planner kit's own test case: cross4_arrow_red_turning_ego with true signal states instead
# of rendered ground-truth boxes (no camera: a few seconds instead of a minute).
name: kit_cross4_arrow_red_truth
description: 'Left-turning ego on S_in_2 during NS through green: its arrow is red while straight is green; must stop.'
scene: cross4
seed: 0
agent: stop_line
perception: truth
group: neighbour
tags: [arrow]
duration_s: 30
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
exercises: {arrival: red, neighbour_state: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
