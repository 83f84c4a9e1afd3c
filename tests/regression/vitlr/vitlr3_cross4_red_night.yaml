name: vitlr3_cross4_red_night
description: 'Matrix: vitlr3 (int8) on cross4_red_night.'
scene: cross4
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: lighting
tags: [vitlr, matrix]
duration_s: 30
ego: {depart_s: 20.0}
conditions: {preset: night}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
