name: cross4_yellow_inside_dilemma
description: 'Yellow onset at t=30 s with the ego about 29 m out at 13.9 m/s: cannot stop comfortably, goes legally.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [timing, yellow]
fast: true
duration_s: 25
ego: {depart_s: 11.5}
exercises: {arrival: yellow_inside_dilemma}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0}
