name: cross4_red_yaw_1deg
description: Red arrival with a fixed 1 deg yaw localization error the selector does not model.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: localization
tags: [yaw]
duration_s: 30
ego: {depart_s: 20.0}
conditions:
  localization_noise: {offset_yaw_rad: 0.017453}
exercises: {arrival: red, localization_yaw_rad: 0.016}
expect: {red_violations: 0}
