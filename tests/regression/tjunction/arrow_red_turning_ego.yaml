name: tjunction_arrow_red_turning_ego
description: 'E_in_1 left turn at main green: its arrow is red while straight is green; must stop.'
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: neighbour
tags: [arrow]
fast: false
duration_s: 30
ego: {depart_s: 0.0}
exercises: {arrival: red, neighbour_state: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
