name: arterial_vitlr3_yellow_inside_dilemma_wide
description: "ViTLR-3 (int8) on the 70 km/h arterial, the wide camera alone (the rig's reference pair): yellow onset at J1 with the ego about 70 m out at 18-19 m/s (stopping distance about 78 m): it cannot stop comfortably and goes legally."
scene: arterial
seed: 0
agent: stop_line
perception: vitlr3
backend: int8
group: nominal
tags: [vitlr, int8, arterial, far, wide]
duration_s: 40
cameras: wide
ego: {depart_s: 27.0}
exercises: {arrival: yellow_inside_dilemma}
expect: {red_violations: 0, amber_violations: 0, stopped_correctly: 0}
