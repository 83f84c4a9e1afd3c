# A planted hang: the agent never returns from its first act(). The case's own limit is short.
name: fault_sleeps_forever
description: Planted fault, a hung case; it must time out as an error.
scene: cross4
seed: 0
agent: agents/sleeper.py
perception: truth
duration_s: 12
timeout_s: 15
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
expect: {red_violations: 0}
