name: arterial_vitlr3_red_arrival_wide
description: "ViTLR-3 (int8) on the 70 km/h arterial, the wide camera alone (the rig's reference pair): ego 547 m out at 19 m/s, J1 turns yellow when it is 200 m out and red before it arrives."
scene: arterial
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: nominal
tags: [vitlr, int8, arterial, far, wide]
duration_s: 45
cameras: wide
ego: {depart_s: 44}
exercises: {arrival: red}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: '>=1', hard_brakes: 0}
