# Every target creates and uses .venv; a fresh machine needs only python3 (>= 3.11).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test mutation bench clean-cache clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[dev,dask]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/rockdem demo

test: $(STAMP) clean-cache
	$(BIN)/python -m pytest

# the mutation check: deliberate bugs (tests/mutation/mutations.py) the suite must catch; slow (tens of minutes)
mutation: $(STAMP)
	$(BIN)/python tests/mutation/run.py

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

# Numba's cache does not notice edits to called kernels: start tests from a clean cache.
clean-cache:
	find src -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-cache
	rm -rf $(VENV) .pytest_cache
