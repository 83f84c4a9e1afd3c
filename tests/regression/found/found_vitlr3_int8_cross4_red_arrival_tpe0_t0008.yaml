# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_int8_cross4_red_arrival.yaml --space docs/search/space_released_red.yaml --trials 200 --out out/search_released_cross4_v2  (trial 8)
# A false stop (cause: the arbiter): a far YELLOW misread at 121-128 m timed out to UNKNOWN and the true GREEN stayed
# unconfirmed to 3.6 m before the line (YELLOW -> GREEN is not in the program). Not reduced; the trial's values rounded
# (the study's database was lost with its machine): false_stops 1 at e730c69, 0 with the arbiter's stale-yellow rule.
# The hard brake at 2 s is car following at departure (15.6 m/s behind the leader), the same before and after.
name: found_vitlr3_int8_cross4_red_arrival_tpe0_t0008
description: 'Found by a search from vitlr3_int8_cross4_red_arrival: a false stop (false_stop_margin_s -24.3).'
scene: cross4
seed: 970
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
  depart_s: 1.58
  depart_speed_mps: 15.57
expect:
  red_violations: 0
  false_stops: 0
conditions:
  ev_offset: -2.35
  flicker_duty: 0.60
  localization_noise:
    offset_lat_m: 0.96
  sun_elevation_deg: 58.5
fast: false
