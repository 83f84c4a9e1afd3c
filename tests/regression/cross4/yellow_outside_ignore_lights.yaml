name: cross4_yellow_outside_ignore_lights
description: 'Signal-blind agent at a yellow onset 80 m out: it keeps going and reaches the line after the yellow has ended, so it runs the red.'
scene: cross4
seed: 0
agent: ignore_lights
perception: none
group: nominal
tags: [timing, reference, yellow]
duration_s: 25
ego: {depart_s: 15.2}
exercises: {arrival: yellow_outside_dilemma}
expect: {red_violations: '>=1'}
