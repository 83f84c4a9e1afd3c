name: cross4_red_to_green
description: S_in_1 straight; arrives at red, the light turns green at t=100 s, crosses on green.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing]
duration_s: 40
ego: {depart_s: 75.0}
exercises: {arrival: red_to_green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1', false_stops: 0}
