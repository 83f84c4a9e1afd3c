# The search's test case: cross4's northbound approach, the planted weak stack, true signal states
# (no camera: a trial takes seconds). The nominal departure stops at red; others need not.
name: cross4_weak_stack
description: 'The weak stack (YELLOW read as GREEN, 2 m/s^2 brakes) on the S_in_1 approach.'
scene: cross4
seed: 0
agent: ../weak_agent.py
perception: truth
group: nominal
duration_s: 30
ego: {depart_s: 20.0}
expect: {red_violations: 0, amber_violations: 0}
