name: falsego_onnx_cross4_seed103
description: 'Unscripted: python -m tlsim.run --scene cross4 --seed 103 --duration 45 --backend onnx, as a new user runs it. Before program-aware arbitration (the run in issue 34): 0 red violations, 0 false-go frames by the per-frame count, selector accuracy 0.970.'
scene: cross4
seed: 103
agent: stop_line
perception: vitlr3
backend: onnx
group: nominal
tags: [vitlr, falsego, unscripted]
duration_s: 45
expect: {red_violations: 0, false_go_frames: 0}
