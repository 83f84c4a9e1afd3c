# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_int8_cross4_red_arrival.yaml --space docs/search/space_released_red.yaml --trials 200 --sampler tpe --seed 0 --out out/search_released_cross4  (trial 166)
# false_go_margin_s -0.134 (violations), reduced to the parameters it needs.
# expect is the safe outcome, so this case fails until the stack is fixed.
# Cause: the arbiter (docs/experiments.md 14.9). A yellow onset met 85-105 m out is read RED and
# YELLOW by turns; each colour alone is too short to confirm, so GREEN stays shown past the lag.
name: found_vitlr3_int8_cross4_red_arrival_tpe0_t0166
description: 'Found by a search from vitlr3_int8_cross4_red_arrival: false_go_margin_s
  -0.134.'
scene: cross4
seed: 665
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
  depart_s: 16.451477445178316
  depart_speed_mps: 8.365582965895255
expect:
  false_go_frames: 0
conditions:
  ev_offset: -1.7414080631249087
  localization_noise: {}
  sun_elevation_deg: 41.699376820825286
fast: false
