# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_int8_cross4_red_arrival.yaml --space docs/search/space_released_red.yaml --trials 200 --out out/search_released_cross4  (trial 22)
# red_margin_m -16.076 (violations); not reduced (the search was stopped before its reduce step).
# expect is the safe outcome: it failed on the stack at ec03ad5 (the planner's yellow go, fixed in 8b3082e).
name: found_vitlr3_int8_cross4_red_arrival_tpe0_t0022
description: 'Found by a search from vitlr3_int8_cross4_red_arrival: red_margin_m
  -16.076.'
scene: cross4
seed: 66
agent: stop_line
perception: vitlr3
backend: int8
group: found
tags:
- found
- int8
- vitlr
duration_s: 30
ego:
  depart_s: 11.13557163896045
  depart_speed_mps: 8.187574309453673
expect:
  red_violations: 0
conditions:
  ev_offset: -1.3997620549725418
  flicker_duty: 0.9424160350464225
  localization_noise:
    offset_lat_m: -0.25939874901111504
  sun_elevation_deg: 9.111034218440896
fast: false
