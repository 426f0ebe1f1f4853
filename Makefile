# One-command set-up: every target creates .venv (Python 3.11) and installs the package when needed.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench clean

$(STAMP): setup.py setup.cfg package.xml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	touch $(VENV)/COLCON_IGNORE
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[ros,test]'
	touch $(STAMP)

## demo: the main job, planner_node + sim_node closing the loop over DDS on the embedded seed
## moving-obstacle scenario (writes out/demo.json and out/demo.png; `make demo BAG=out/demo.mcap`
## also records the run as an MCAP bag)
demo: $(STAMP)
	$(PY) -m ugv_ps_planner.ros.demo --json out/demo.json --plot out/demo.png $(if $(BAG),--bag $(BAG))

## test: the whole test suite
test: $(STAMP)
	$(PY) -m pytest -q -n 2 --dist loadgroup test

## bench: the benchmarks (tables go to bench/results/)
bench: $(STAMP)
	$(PY) bench/table1.py
	$(PY) bench/speed.py
	$(PY) bench/convergence.py
	$(PY) bench/closed_loop.py --named
	$(PY) bench/closed_loop.py --perception scan
	for k in 1 2 4; do $(PY) bench/closed_loop.py --planners ps --count 40 --named --timing iterations --slowdown $$k --name slowdown_$$k; done
	$(PY) bench/peers.py
	$(PY) bench/ros_timing.py
	$(PY) bench/fault_injection.py
	$(PY) bench/fuzz_soak.py --minutes 15

clean:
	rm -rf $(VENV) out build install log
