# Two commands do all the set-up: `make demo` and `make test`. Both create .venv if it is
# missing and install the project with its dev extras, then rknn-toolkit2 with --no-deps
# (its declared pins would pull old CUDA torch builds; the pins it really needs are in
# pyproject.toml). The stamp file makes a second run install nothing. The Ray extra (the suite's
# --backend ray) comes with the dev set-up. --no-compile: compiling every installed file to
# bytecode is most of an install from local wheels (torch: 55 s with it, 15 s without); Python
# compiles the modules it imports, once.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.tlsim-installed
RKNN := rknn-toolkit2==2.5.0

.PHONY: install demo test suite repeat bench clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml Makefile | $(BIN)/python
	$(BIN)/pip install --quiet --upgrade "pip>=24"
	$(BIN)/pip install --quiet --no-compile -e '.[dev,ray]'
	$(BIN)/pip install --quiet --no-compile --no-deps $(RKNN)
	$(BIN)/python -c "import libsumo, pybullet, torch, rknn.api, gymnasium, highway_env, cv2, onnx, onnxruntime, ray, ray.rllib"
	$(BIN)/ruff --version
	touch $(STAMP)

install: $(STAMP)

demo: install
	$(BIN)/python -m tlsim.run --scene cross4

# Lint and format checks first (seconds), then two xdist workers, one per core;
# tests/conftest.py groups each module onto one worker. One torch / onnxruntime thread per
# process: the workers and the suites they start share the cores, and a second thread there
# only competes (about twice the CPU for the same inference, docs/experiments.md, section 10).
test: install
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	OMP_NUM_THREADS=1 $(BIN)/python -m pytest -q -m "not slow" -n 2 --dist loadgroup --durations=15

# The whole regression suite (every case, against the committed baseline; report in out/suite),
# then the slow tests. An interrupted suite resumes: run `make suite` again.
suite: install
	$(BIN)/python -m tlsim.suite --baseline tests/regression/baseline.json --out out/suite --workers 2
	$(BIN)/python -m pytest -q -m slow

# Every case three times in fresh processes: names each case whose results differ (out/repeat/repeat.md).
# About three whole-suite runs; resumable like the suite.
repeat: install
	$(BIN)/python -m tlsim.suite --repeat 3 --workers 2 --no-video --out out/repeat

bench: install
	$(BIN)/python -m tlsim.bench traffic --json out/bench/traffic.json
	$(BIN)/python -m tlsim.bench render --json out/bench/render.json
	$(BIN)/python -m tlsim.bench loop --json out/bench/loop.json
	$(BIN)/python -m tlsim.bench env --json out/bench/env.json

clean-venv:
	rm -rf $(VENV)
