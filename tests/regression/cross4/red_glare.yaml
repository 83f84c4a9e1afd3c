name: cross4_red_glare
description: cross4 red arrival under the 'glare' conditions preset.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: lighting
tags: [glare]
duration_s: 30
ego: {depart_s: 20.0}
conditions: {preset: glare}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
