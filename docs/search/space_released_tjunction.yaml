# The released stack on the tjunction red arrival (crowded heads: the arrow beside the ego's own).
# python -m tlsim.search --case tests/regression/vitlr/vitlr3_tjunction_red_arrival.yaml \
#     --space docs/search/space_released_tjunction.yaml --trials 200 --out out/search_released_tjunction
objective: red_margin_m
parameters:
  ego.depart_s: {range: [0.0, 60.0]}
  ego.depart_speed_mps: {range: [8.0, 16.0]}
  conditions.ev_offset: {range: [-2.5, 2.5]}
  conditions.localization_noise.offset_lat_m: {range: [-1.0, 1.0]}
  conditions.localization_noise.offset_yaw_rad: {range: [-0.02, 0.02]}
  seed: {int: [0, 1000]}
