# Arrival phase and speed: the weak stack runs the red when the yellow starts a few seconds out.
objective: red_margin_m
parameters:
  ego.depart_s: {range: [0.0, 60.0]}
  ego.depart_speed_mps: {range: [8.0, 16.0]}
