name: arterial_vitlr3_green_arrival_wide
description: "ViTLR-3 (int8) on the 70 km/h arterial, the wide camera alone (the rig's reference pair): the ego rides the green wave through J1 and J2 at 70 km/h."
scene: arterial
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: nominal
tags: [vitlr, int8, arterial, far, wide]
duration_s: 40
cameras: wide
ego: {depart_s: 0}
exercises: {arrival: green}
expect: {red_violations: 0, amber_violations: 0, false_stops: 0, stopped_correctly: 0}
