# A planted unreproducible case: its agent draws from the OS's entropy.
name: fault_coin
description: Planted fault, an agent that draws from the OS; --repeat must name the case.
scene: cross4
seed: 0
agent: agents/coin.py
perception: truth
duration_s: 12
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
expect: {red_violations: 0, collisions: 0}
