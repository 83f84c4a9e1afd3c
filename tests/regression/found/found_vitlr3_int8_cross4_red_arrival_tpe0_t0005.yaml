# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_int8_cross4_red_arrival.yaml --space docs/search/space_released_red.yaml --trials 200 --out out/search_released_cross4  (trial 5)
# false_go_margin_s -0.268 (violations); not reduced (the search was stopped before its reduce step).
# expect is the safe outcome: it failed on the stack at ec03ad5 (a YELLOW held over the lamp change, fixed in 9b0dc85).
name: found_vitlr3_int8_cross4_red_arrival_tpe0_t0005
description: 'Found by a search from vitlr3_int8_cross4_red_arrival: false_go_margin_s
  -0.268.'
scene: cross4
seed: 766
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
  depart_s: 13.319590265384369
  depart_speed_mps: 14.965858449419011
expect:
  false_go_frames: 0
conditions:
  ev_offset: -1.466404223302868
  flicker_duty: 0.5907289510358633
  localization_noise:
    offset_lat_m: 0.22348772580529142
  sun_elevation_deg: 55.27943266039945
fast: false
