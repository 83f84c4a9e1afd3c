name: cross4_red_oracle_agent
description: The stop-line planner on the true state (no camera) at red.
scene: cross4
seed: 0
agent: oracle
perception: none
group: nominal
tags: [timing, reference]
fast: true
duration_s: 30
ego: {depart_s: 20.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
