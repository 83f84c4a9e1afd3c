name: corridor_red_ignore_lights
description: The signal-blind reference agent off the green wave runs red.
scene: corridor
seed: 0
agent: ignore_lights
perception: none
group: nominal
tags: [reference]
duration_s: 60
ego: {start_lane: W_J1_1, depart_s: 30.0}
exercises: {arrival: red}
expect: {red_violations: '>=1'}
