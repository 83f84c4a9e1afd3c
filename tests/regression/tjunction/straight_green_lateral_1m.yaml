name: tjunction_straight_green_lateral_1m
description: 'E_in_0 straight at green with a 1.0 m lateral error towards the left-arrow lane: must not take the red arrow.'
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: localization
tags: [lateral, arrow]
duration_s: 25
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 0.0}
conditions:
  localization_noise: {offset_lat_m: 1.0}
exercises: {arrival: green, localization_lat_m: 0.9}
expect: {red_violations: 0}
