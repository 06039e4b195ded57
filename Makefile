# Two commands on a fresh machine: `make demo` and `make test`. Both create .venv if it is missing.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: test demo demo-chamfer demo-surface demo-coverage demo-robustness experiment bench clean

$(VENV)/.installed: pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[test,bench]'
	$(PY) -m geodmp_drake.impedance_kernel  # compile the impedance law once (numba caches it)
	touch $@

test: $(VENV)/.installed
	$(PY) -m pytest -q

# `make demo` runs both grinding scenarios (about 10 s + 20 s on a 2-core machine); each also has its own target.
demo: demo-chamfer demo-surface

demo-chamfer: $(VENV)/.installed
	$(PY) diagrams/chamfer_grinding.py --out $(OUT)/chamfer --view-png

demo-surface: $(VENV)/.installed
	$(PY) diagrams/surface_grinding.py --out $(OUT)/surface --view-png

# Not part of `make demo`: the paper's 13 fine-grinding passes a1-a7, b1-b6 over the panel, one run each (about
# 117 s simulated, 105 s on a 2-core machine); PASSES=a or b for one set, QUICK=1 for only the outermost two of each.
demo-coverage: $(VENV)/.installed
	$(PY) diagrams/surface_coverage.py --out $(OUT)/surface_coverage --passes $(or $(PASSES),all) $(if $(QUICK),--quick)

# Not part of `make demo`: 50 seeded chamfer runs with the part misplaced, other forces and feeds and a push, on a
# local Dask cluster (WORKERS=N processes, default the cores); rerunning resumes (see README, Sweeps).
demo-robustness: $(VENV)/.installed
	$(VENV)/bin/geodmp-drake sweep diagrams/robustness.yaml --out $(OUT)/robustness $(if $(WORKERS),--workers $(WORKERS))

# The grinding experiments judged by the ground part (geodmp_drake/experiments): the chamfer per orientation
# method, the coating over the panel's fine passes (each at most 15 min on a 2-core machine).
experiment: $(VENV)/.installed
	$(VENV)/bin/geodmp-drake experiment chamfer --out $(OUT)/experiment_chamfer
	$(VENV)/bin/geodmp-drake experiment surface --out $(OUT)/experiment_surface

bench: $(VENV)/.installed
	$(PY) bench/orientation_accuracy.py --out bench/results
	$(PY) bench/rlasa.py --out bench/results
	$(PY) bench/speed.py --out bench/results
	$(PY) bench/simulation_speed.py --out bench/results
	$(PY) bench/surface_encoding.py --out bench/results
	$(PY) bench/sweep_speed.py --out bench/results
	$(PY) bench/removal_cost.py --out bench/results
	$(PY) bench/wiping.py --out bench/results
	$(PY) bench/repeats.py --out bench/results
	$(PY) bench/drake_feed.py --out bench/results
	$(PY) bench/fit_floor.py --out bench/results
	$(PY) bench/model_error.py --out bench/results

clean:
	rm -rf $(VENV) $(OUT)
