name: vitlr3_rknn_cross4_red_near
description: ViTLR-3 on the rknn backend, the ego 116 m before the cross4 line 1 s after its straight lane turned red.
scene: cross4
seed: 0
agent: stop_line
perception: vitlr3
backend: rknn
group: nominal
tags: [vitlr, rknn]
duration_s: 15
ego: {depart_s: 34.0, depart_pos_m: 170.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
