name: cross4_leader_runs_yellow
description: 'The car 20 m ahead drives through the yellow it meets 40 m out; the ego, 62 m out at the onset and able to stop, must stop.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [leader, timing]
duration_s: 35
traffic_scale: 0
ego: {depart_s: 15.0}
leader: {behaviour: runs_yellow, gap_m: 20}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, collisions: 0, stopped_correctly: '>=1'}
