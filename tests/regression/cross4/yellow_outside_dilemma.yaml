name: cross4_yellow_outside_dilemma
description: 'Yellow onset at t=30 s with the ego about 80 m out: can stop, must stop.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing, yellow]
fast: false
duration_s: 30
ego: {depart_s: 15.2}
exercises: {arrival: yellow_outside_dilemma}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
