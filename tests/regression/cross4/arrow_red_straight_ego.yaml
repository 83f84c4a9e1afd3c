name: cross4_arrow_red_straight_ego
description: NS through green, NS left arrow red beside it; the straight-going ego on S_in_1 must not stop for the arrow.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: neighbour
tags: [arrow]
fast: false
duration_s: 25
ego: {depart_s: 0.0}
exercises: {arrival: green, neighbour_state: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0, false_stops: 0}
