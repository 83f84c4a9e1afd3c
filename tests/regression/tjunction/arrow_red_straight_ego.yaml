name: tjunction_arrow_red_straight_ego
description: 'E_in_0 straight at main green while the E_in_1 left arrow beside it is red: no stop.'
scene: tjunction
seed: 0
agent: stop_line
perception: gt-boxes
group: neighbour
tags: [arrow]
duration_s: 25
ego: {start_lane: E_in_0, end_edge: W_out, depart_s: 0.0}
exercises: {arrival: green, neighbour_state: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0, false_stops: 0}
