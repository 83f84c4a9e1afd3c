# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_tjunction_red_arrival.yaml --space docs/search/space_released_tjunction.yaml --trials 200 --sampler tpe --seed 0 --out out/search_released_tjunction  (trial 101)
# amber_margin_m -8.207, false_go_margin_s -0.134 (violations). Not reduced: this study's reduction,
# run while any one violation sufficed, dropped the EV offset and the departure speed, and with
# the speed the amber violation
# (1 false-go frame remained); these are the trial's own values.
# expect is the safe outcome, so this case fails until the stack is fixed.
# Cause: the selector and the arbiter (docs/experiments.md 14.10). Under the 0.9 m lateral offset
# the ego head's circle takes the red left arrow's detection beside it in some frames, so after the
# yellow onset (31 m out at 9 m/s) the reads go RED, YELLOW, RED, RED, YELLOW; each colour alone is
# too short to confirm, YELLOW is shown 0.6 s late, and the yellow rule finds no comfortable stop.
name: found_vitlr3_tjunction_red_arrival_tpe0_t0101
description: 'Found by a search from vitlr3_tjunction_red_arrival: amber_margin_m
  -8.207, false_go_margin_s -0.134.'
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
  depart_s: 10.111949019710657
  depart_speed_mps: 14.918277433497323
expect:
  amber_violations: 0
  false_go_frames: 0
conditions:
  ev_offset: -0.23604957259109097
  localization_noise:
    offset_lat_m: 0.8977296353049429
    offset_yaw_rad: -0.00813738311313016
fast: false
