name: vitlr1_cross4_green_arrival
description: 'Matrix: vitlr1 (int8) on cross4_green_arrival.'
scene: cross4
seed: 0
agent: stop_line
perception: vitlr1
backend: int8
group: nominal
tags: [vitlr, matrix]
duration_s: 25
ego: {depart_s: 0.0}
exercises: {arrival: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0, false_stops: 0}
