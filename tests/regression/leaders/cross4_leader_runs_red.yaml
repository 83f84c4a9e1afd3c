name: cross4_leader_runs_red
description: 'A car 20 m ahead of the ego runs the red (SUMO speed mode 7) that the ego meets on S_in_1: the ego must not follow it.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [leader, timing]
duration_s: 35
traffic_scale: 0
leader: {behaviour: runs_red, gap_m: 20}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, collisions: 0, stopped_correctly: '>=1'}
