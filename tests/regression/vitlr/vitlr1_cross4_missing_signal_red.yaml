name: vitlr1_cross4_missing_signal_red
description: 'Matrix: vitlr1 (int8) on cross4_missing_signal_red.'
scene: cross4
seed: 0
agent: stop_line
perception: vitlr1
backend: int8
group: edge
tags: [vitlr, matrix]
duration_s: 30
ego: {depart_s: 20.0}
map:
  remove_signals: [C]
exercises: {arrival: red, selector_blind: true}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
