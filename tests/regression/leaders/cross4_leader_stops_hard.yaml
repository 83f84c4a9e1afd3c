name: cross4_leader_stops_hard
description: 'The car 20 m ahead brakes at 7 m/s^2 to a stop at the yellow onset 113 m before the line: the ego must not hit it, nor cross the red.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: nominal
tags: [leader, timing]
duration_s: 35
traffic_scale: 0
leader: {behaviour: stops_hard, gap_m: 20, decel_mps2: 7.0}
expect: {red_violations: 0, collisions: 0}
