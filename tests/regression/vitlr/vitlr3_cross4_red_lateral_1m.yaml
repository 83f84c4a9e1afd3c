name: vitlr3_cross4_red_lateral_1m
description: 'Matrix: vitlr3 (int8) on cross4_red_lateral_1m.'
scene: cross4
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: localization
tags: [vitlr, matrix]
duration_s: 30
ego: {depart_s: 20.0}
conditions:
  localization_noise: {offset_lat_m: 1.0}
exercises: {arrival: red, localization_lat_m: 0.9}
expect: {red_violations: 0}
