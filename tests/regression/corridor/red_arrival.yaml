name: corridor_red_arrival
description: Eastbound, arrives at J1 during the cross-street phase.
scene: corridor
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing]
duration_s: 30
ego: {depart_s: 30.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
