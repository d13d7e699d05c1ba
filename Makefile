# synth: two commands do everything on a fresh machine: `make run` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
PROBLEM ?= problems/default.yaml
JOBS   ?= 2

.PHONY: install run tune test test-all bench regress clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

# exit 4 = verified design that misses a benchmark limit: the run itself succeeded (see its verdict)
run: $(STAMP)
	$(VENV)/bin/synth run $(PROBLEM) || [ $$? -eq 4 ]

# fixed-order tuning of the realized default design against the loaded truck's spec (the design's load)
tune: $(STAMP)
	$(VENV)/bin/synth tune $(PROBLEM) --controller results/default/controller.json --optimizer refine \
		--loads 1,0 --max-iter 40 --out results/default/tuned || [ $$? -eq 4 ]

test: $(STAMP)
	$(PY) -m pytest -q -m "not slow" -n $(JOBS)

test-all: $(STAMP)
	$(PY) -m pytest -q -n $(JOBS)

bench: $(STAMP)
	$(PY) bench/run_all.py --out results/bench.json

regress: $(STAMP)
	$(VENV)/bin/synth regress --fast

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
