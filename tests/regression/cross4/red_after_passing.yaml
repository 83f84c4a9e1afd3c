name: cross4_red_after_passing
description: 'Crosses on green at t~29.4 s; the light turns yellow at 30 s and red at 33 s behind it: no violation.'
scene: cross4
seed: 0
agent: stop_line
perception: gt-boxes
group: edge
tags: [timing]
fast: false
duration_s: 25
ego: {depart_s: 9.0}
exercises: {red_after_crossing: true}
expect: {red_violations: 0, amber_violations: 0}
