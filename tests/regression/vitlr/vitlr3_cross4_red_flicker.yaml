name: vitlr3_cross4_red_flicker
description: 'Matrix: vitlr3 (int8) on cross4_red_flicker.'
scene: cross4
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: lighting
tags: [vitlr, matrix]
duration_s: 30
ego: {depart_s: 20.0}
conditions: {preset: flicker}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
