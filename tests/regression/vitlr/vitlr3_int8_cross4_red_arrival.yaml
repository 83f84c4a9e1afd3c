name: vitlr3_int8_cross4_red_arrival
description: ViTLR-3 on the int8 backend (the reference pair of vitlr3_rknn_cross4_red_arrival) at the cross4 red arrival.
scene: cross4
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: nominal
tags: [vitlr, int8]
duration_s: 30
ego: {depart_s: 20.0}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1'}
