name: sumo_square_green_arrival
description: 'SUMO''s game ''square'' network, auto route top1B1 towards B1: green.'
scene: game:square.sumocfg
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [real_network]
duration_s: 25
ego: {depart_s: 5.0}
exercises: {arrival: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0}
