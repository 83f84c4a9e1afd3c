name: sumo_cross_green_arrival
description: 'SUMO''s game ''cross'' network, auto route from 4fi: green from t=6 s on.'
scene: game:cross.sumocfg
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [real_network]
duration_s: 25
ego: {depart_s: 5.0}
exercises: {arrival: green}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0, false_stops: 0}
