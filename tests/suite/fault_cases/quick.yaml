# The fault tests' healthy case: the kit's truth-perception stop at red (no camera), cut short.
name: fault_quick_truth
description: A healthy case beside the planted faults; it must pass whatever they do.
scene: cross4
seed: 0
agent: stop_line
perception: truth
duration_s: 12
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
expect: {red_violations: 0, collisions: 0}
