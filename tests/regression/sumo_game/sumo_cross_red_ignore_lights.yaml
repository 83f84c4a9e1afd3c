name: sumo_cross_red_ignore_lights
description: The signal-blind reference agent on SUMO's 'cross' runs its red.
scene: game:cross.sumocfg
seed: 1
agent: ignore_lights
perception: none
group: nominal
tags: [real_network, reference]
duration_s: 25
ego: {depart_s: 0.0}
exercises: {arrival: red}
expect: {red_violations: '>=1'}
