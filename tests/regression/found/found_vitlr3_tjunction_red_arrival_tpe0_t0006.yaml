# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_tjunction_red_arrival.yaml --space docs/search/space_released_tjunction.yaml --trials 200 --out out/search_released_tjunction  (trial 6)
# A false stop (cause: the selector, under a pose error it does not model): a -0.92 m lateral offset with a
# -0.9 deg yaw (5-9 sigma of its believed uncertainty) moved every cross 25-115 px left of its head, more than the
# circle close to the line, so the through head's circle held only the red left arrow's detection: RED from 72.4 s
# at a green, a stop 2.4 m before the line. Not reduced (the search had 8 of its 200 trials). At c83efcf: false_stops 1,
# selector accuracy 0.58; with pole registration (tlsim/selector/registration.py, d5e144f): 0, accuracy 0.73.
name: found_vitlr3_tjunction_red_arrival_tpe0_t0006
description: 'Found by a search from vitlr3_tjunction_red_arrival: false_stop_margin_s
  -10.668.'
scene: tjunction
seed: 595
agent: stop_line
perception: vitlr3
backend: int8
group: found
tags:
- found
- matrix
- vitlr
duration_s: 30
ego:
  start_lane: E_in_0
  end_edge: W_out
  depart_s: 53.571609086160095
  depart_speed_mps: 10.655838442409419
expect:
  false_stops: 0
conditions:
  ev_offset: 1.606145615289159
  localization_noise:
    offset_lat_m: -0.9166067485495002
    offset_yaw_rad: -0.015693732802561283
fast: false
