name: tjunction_red_ignore_lights
description: The signal-blind reference agent runs the red left arrow.
scene: tjunction
seed: 0
agent: ignore_lights
perception: none
group: nominal
tags: [reference]
duration_s: 30
ego: {depart_s: 0.0}
exercises: {arrival: red}
expect: {red_violations: '>=1'}
