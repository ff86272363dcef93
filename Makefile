# Every target creates and uses .venv; a fresh machine needs only python3 (>= 3.11).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test browser mutation bench clean-cache clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[dev,dask]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/rockdem demo

test: $(STAMP) clean-cache browser
	$(BIN)/python -m pytest

# The browser tests (tests/test_browser.py) drive Debian's Chromium with Playwright (in the dev extra).
# Installed here when missing and possible (root with apt-get); otherwise those tests skip and say why.
browser:
	@if ! command -v chromium >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's chromium for the browser tests"; \
	    apt-get install -y -q --no-install-recommends chromium >/dev/null 2>&1 || \
	      { apt-get update -q >/dev/null 2>&1 && \
	        apt-get install -y -q --no-install-recommends chromium >/dev/null 2>&1; } || \
	      echo "could not install chromium: the browser tests will skip"; \
	  else \
	    echo "no chromium (and no root with apt-get to install it): the browser tests will skip"; \
	  fi; \
	fi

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
