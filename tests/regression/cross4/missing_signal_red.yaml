name: cross4_missing_signal_red
description: 'Junction C''s heads are missing from the HD map: the selector stays unknown and the planner stops (here at a red).'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: edge
tags: [map]
duration_s: 30
ego: {depart_s: 20.0}
map:
  remove_signals: [C]
exercises: {arrival: red, selector_blind: true}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
