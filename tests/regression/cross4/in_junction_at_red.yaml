name: cross4_in_junction_at_red
description: 'Left turn from S_in_2 behind a slow truck: enters on the green arrow, still in the junction when it turns red.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: edge
tags: [arrow, truck]
duration_s: 40
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 20.0}
extra_routes: [trucks_left_queue.rou.xml]
exercises: {in_junction_at_red: true}
expect: {red_violations: 0, amber_violations: 0}
