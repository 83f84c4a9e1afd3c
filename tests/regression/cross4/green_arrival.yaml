name: cross4_green_arrival
description: S_in_1 straight; arrives and crosses during NS through green.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing]
fast: false
duration_s: 25
ego: {depart_s: 0.0}
exercises: {arrival: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0, false_stops: 0}
