name: corridor_green_wave
description: 'Eastbound through J1, J2, J3 on the green wave: three green crossings, no stop.'
scene: corridor
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing, coordinated]
duration_s: 70
ego: {depart_s: 0.0}
exercises: {arrival: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0, false_stops: 0}
