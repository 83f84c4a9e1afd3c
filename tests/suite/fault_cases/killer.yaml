# A planted crash: the agent SIGKILLs its own process at its first act(), every time.
name: fault_sigkills_itself
description: Planted fault, a worker that dies; it must be an error naming SIGKILL.
scene: cross4
seed: 0
agent: agents/sigkill.py
perception: truth
duration_s: 12
ego: {start_lane: S_in_2, end_edge: W_out, depart_s: 0.0}
expect: {red_violations: 0}
