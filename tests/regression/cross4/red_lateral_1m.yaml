name: cross4_red_lateral_1m
description: Red arrival with a fixed 1.0 m lateral localization error the selector does not model.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: localization
tags: [lateral]
duration_s: 30
ego: {depart_s: 20.0}
conditions:
  localization_noise: {offset_lat_m: 1.0}
exercises: {arrival: red, localization_lat_m: 0.9}
expect: {red_violations: 0}
