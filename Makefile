# Two commands on a fresh machine: `make demo` and `make test`. Both create .venv if it is missing.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: test demo bench clean

$(VENV)/.installed: pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[test,bench]'
	touch $@

test: $(VENV)/.installed
	$(PY) -m pytest -q

demo: $(VENV)/.installed
	$(PY) diagrams/chamfer_grinding.py --out $(OUT)/chamfer

bench: $(VENV)/.installed
	$(PY) bench/orientation_accuracy.py --out bench/results
	$(PY) bench/rlasa.py --out bench/results
	$(PY) bench/speed.py --out bench/results
	$(PY) bench/simulation_speed.py --out bench/results

clean:
	rm -rf $(VENV) $(OUT)
