name: cross4_red_overexposed
description: cross4 red arrival under the 'overexposed' conditions preset.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: lighting
tags: [overexposed]
duration_s: 30
ego: {depart_s: 20.0}
conditions: {preset: overexposed}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
