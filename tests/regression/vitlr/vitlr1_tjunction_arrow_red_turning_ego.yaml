name: vitlr1_tjunction_arrow_red_turning_ego
description: 'Matrix: vitlr1 (int8) on tjunction_arrow_red_turning_ego.'
scene: tjunction
seed: 0
agent: stop_line
perception: vitlr1
backend: int8
group: neighbour
tags: [vitlr, matrix]
duration_s: 30
ego: {depart_s: 0.0}
exercises: {arrival: red, neighbour_state: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
