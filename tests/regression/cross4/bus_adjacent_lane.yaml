name: cross4_bus_adjacent_lane
description: A bus on S_in_0 drives beside the ego and hides the near-side pole head; arrival at red.
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: occlusion
tags: [bus]
duration_s: 30
ego: {depart_s: 20.0}
extra_routes: [bus_beside_ego.rou.xml]
exercises: {arrival: red, occluded_head: true}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
