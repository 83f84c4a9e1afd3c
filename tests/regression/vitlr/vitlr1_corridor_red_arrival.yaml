name: vitlr1_corridor_red_arrival
description: 'Matrix: vitlr1 (int8) on corridor_red_arrival.'
scene: corridor
seed: 0
agent: stop_line
perception: vitlr1
backend: int8
group: nominal
tags: [vitlr, matrix]
duration_s: 30
ego: {depart_s: 30.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
