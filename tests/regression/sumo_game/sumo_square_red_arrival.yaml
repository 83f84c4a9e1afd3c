name: sumo_square_red_arrival
description: 'SUMO''s game ''square'' network (12 signals), A1B1 towards B1: red.'
scene: game:square.sumocfg
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [real_network]
duration_s: 25
ego: {start_lane: A1B1_0, end_edge: B1right1, depart_s: 30.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
