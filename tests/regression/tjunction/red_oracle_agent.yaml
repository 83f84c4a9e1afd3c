name: tjunction_red_oracle_agent
description: The stop-line planner on the true state at the red left arrow.
scene: tjunction
seed: 0
agent: oracle
perception: none
group: nominal
tags: [reference]
duration_s: 30
ego: {depart_s: 0.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
