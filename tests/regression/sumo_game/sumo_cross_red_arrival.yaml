name: sumo_cross_red_arrival
description: 'SUMO''s game ''cross'' network (tools/game/cross.sumocfg), seeded auto route from 2fi: red for the whole episode.'
scene: game:cross.sumocfg
seed: 1
agent: stop_line
perception: gt-boxes
group: nominal
tags: [real_network]
fast: true
duration_s: 30
ego: {depart_s: 10.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
