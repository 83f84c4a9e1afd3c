name: cross4_missing_signal_green
description: 'Junction C''s heads are missing from the HD map at a green: the unknown fallback stops the ego (a false stop, the price of the fallback).'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: edge
tags: [map]
duration_s: 29
ego: {depart_s: 0.0}
map:
  remove_signals: [C]
exercises: {arrival: green, selector_blind: true}
expect: {red_violations: 0, false_stops: '>=1'}
