# Found by tlsim.search: python -m tlsim.search --case tests/regression/vitlr/vitlr3_tjunction_red_arrival.yaml --space docs/search/space_released_tjunction.yaml --trials 200 --sampler tpe --seed 0 --out out/search_released_tjunction  (trial 179)
# amber_margin_m -5.022, false_go_margin_s -0.067 (violations), reduced to the parameters it needs.
# expect is the safe outcome, so this case fails until the stack is fixed.
# Cause: the selector (docs/experiments.md 14.10). For 0.2 s after the yellow onset it selects
# nothing (the YELLOW, read at 0.98, and the red left arrow's RED beside it both fall near the
# projected head), then one lagging GREEN; YELLOW is shown 0.5 s after the onset, 27 m out at
# 11 m/s (the ego accelerating from a GREEN confirmed late, the arrow's RED taken before it),
# where the yellow rule finds no comfortable stop.
name: found_vitlr3_tjunction_red_arrival_tpe0_t0179
description: 'Found by a search from vitlr3_tjunction_red_arrival: amber_margin_m
  -5.022, false_go_margin_s -0.067.'
scene: tjunction
seed: 0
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
  depart_s: 10.139520779133571
expect:
  amber_violations: 0
  false_go_frames: 0
conditions:
  ev_offset: 0.7410359056216052
  localization_noise: {}
fast: false
