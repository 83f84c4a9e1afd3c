# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_int8_cross4_red_arrival.yaml --space docs/search/space_released_red.yaml --trials 200 --out out/search_released_cross4  (trial 31)
# red_margin_m -16.077 (violations); not reduced (the search was stopped before its reduce step).
# expect is the safe outcome: it failed on the stack at ec03ad5 (the planner's yellow go, fixed in 8b3082e).
name: found_vitlr3_int8_cross4_red_arrival_tpe0_t0031
description: 'Found by a search from vitlr3_int8_cross4_red_arrival: red_margin_m
  -16.077.'
scene: cross4
seed: 624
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
  depart_s: 11.49823590299274
  depart_speed_mps: 10.024134214369484
expect:
  red_violations: 0
conditions:
  ev_offset: -1.3108865584795937
  flicker_duty: 0.7099953620171794
  localization_noise:
    offset_lat_m: 0.2773013046127626
  sun_elevation_deg: 19.703687663830223
fast: false
