name: cross4_red_ignore_lights
description: The signal-blind reference agent turns left from S_in_2 on its red arrow (NS through green) and runs it.
scene: cross4
seed: 0
agent: ignore_lights
perception: none
group: nominal
tags: [timing, reference]
fast: true
duration_s: 30
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
exercises: {arrival: red}
expect: {red_violations: '>=1'}
