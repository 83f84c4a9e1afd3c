name: falsego_onnx_tjunction_seed106
description: 'Unscripted: python -m tlsim.run --scene tjunction --seed 106 --duration 45 --backend onnx, as a new user runs it. Before program-aware arbitration (the run in issue 34): 0 red violations, 25 false-go frames by the per-frame count, selector accuracy 0.794.'
scene: tjunction
seed: 106
agent: stop_line
perception: vitlr3
backend: onnx
group: nominal
tags: [vitlr, falsego, unscripted]
duration_s: 45
expect: {red_violations: 0, false_go_frames: 0}
