# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_tjunction_red_arrival.yaml --space docs/search/space_released_tjunction.yaml --trials 200 --sampler tpe --seed 0 --out out/search_released_tjunction  (trial 100)
# amber_margin_m -3.450, false_go_margin_s -0.201 (violations). Not reduced: this study's reduction,
# run while any one violation sufficed, dropped the lateral offset and with it the amber violation
# (1 false-go frame and a correct stop remained); these are the trial's own values.
# expect is the safe outcome, so this case fails until the stack is fixed.
# Cause: the recognizer (docs/experiments.md 14.10). The yellow onset is met 30 m out at 10 m/s;
# the ego head reads YELLOW and GREEN by turns for 0.5 s (a lagging green), so YELLOW is shown
# about 0.5 s late, past the lag allowance, where the yellow rule finds no comfortable stop: it goes.
name: found_vitlr3_tjunction_red_arrival_tpe0_t0100
description: 'Found by a search from vitlr3_tjunction_red_arrival: amber_margin_m
  -3.450, false_go_margin_s -0.201.'
scene: tjunction
seed: 552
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
  depart_s: 10.071062835040806
  depart_speed_mps: 15.630131187015536
expect:
  amber_violations: 0
  false_go_frames: 0
conditions:
  ev_offset: 0.1965090245870618
  localization_noise:
    offset_lat_m: 0.7656245823570387
    offset_yaw_rad: -0.00824519005825272
fast: false
