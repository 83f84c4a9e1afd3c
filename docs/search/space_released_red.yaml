# The released stack (ViTLR-3 int8 + stop_line) at a red arrival: arrival phase and speed, the
# camera's exposure and the sun, LED flicker, a lateral localization offset, and the leader.
# python -m tlsim.search --case tests/regression/vitlr/vitlr3_int8_cross4_red_arrival.yaml \
#     --space docs/search/space_released_red.yaml --trials 200 --out out/search_released_cross4
objective: red_margin_m
parameters:
  ego.depart_s: {range: [0.0, 60.0]}
  ego.depart_speed_mps: {range: [8.0, 16.0]}
  conditions.ev_offset: {range: [-2.5, 2.5]}
  conditions.sun_elevation_deg: {range: [2.0, 60.0]}
  conditions.flicker_duty: {range: [0.2, 1.0]}
  conditions.localization_noise.offset_lat_m: {range: [-1.0, 1.0]}
  seed: {int: [0, 1000]}
