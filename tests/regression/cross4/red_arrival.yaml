name: cross4_red_arrival
description: S_in_1 straight; arrives during the NS left phase (red for straight).
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing]
fast: true
duration_s: 30
ego: {depart_s: 20.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
