name: cross4_stop_past_line
description: 'Left turn from S_in_2 at its red arrow (no queue ahead) with a -2.5 m longitudinal localization error: the planner brakes
  for a line it thinks is 2.5 m farther and ends past the real one; the judge must count it.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: edge
tags: [overshoot]
duration_s: 30
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
conditions:
  localization_noise: {offset_long_m: -2.5}
exercises: {stopped_past_line: true}
expect: {red_violations: 1, stopped_correctly: 0}
