# nonholonomic - the two commands of the README, and a few more.
#   make lab    set up what is missing, then open JupyterLab on notebooks/
#   make test   set up what is missing, then run the whole test suite
# Set up = a virtual environment in .venv with the package installed (editable) with its
# "dev" extra.  Only python3 (3.10+) and make are needed; on Debian, python3-venv is
# installed with apt-get when it is missing and you are root.

PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.installed
JOBS   ?= 2
PORT   ?= 8888

.PHONY: lab test lint setup clean html

setup: $(STAMP)

$(STAMP): pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info >= (3, 10), "Python 3.10 or newer is needed"'
	@if ! $(PYTHON) -m venv $(VENV) 2>/dev/null; then \
	  rm -rf $(VENV); \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "python3-venv is missing: installing it with apt-get"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null; \
	    $(PYTHON) -m venv $(VENV); \
	  else \
	    echo "error: '$(PYTHON) -m venv' failed; install python3-venv (sudo apt-get install python3-venv)"; exit 1; \
	  fi; \
	fi
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	@touch $(STAMP)

lab: $(STAMP)
	$(BIN)/python -m nonholonomic.sim.warmup
	$(BIN)/jupyter lab --notebook-dir=notebooks --ip=127.0.0.1 --port=$(PORT) \
	  $(if $(filter 0,$(shell id -u)),--allow-root)

# One mode: the suite runs every notebook exactly as a reader does (nbmake), once, and keeps each
# execution in build/executed/ (conftest.py); the HTML edition is converted from those executions and
# checked.  The book is never executed twice.  The notebooks run first, in a pytest session of their own,
# so that the two workers share out the long items alone and the browser tests' kernels never compete with
# theirs.
test: $(STAMP)
	rm -rf build/executed build/html
	$(BIN)/python -m nonholonomic.sim.warmup
	$(BIN)/python -m pytest -n $(JOBS) --dist worksteal notebooks
	$(BIN)/python -m pytest -n $(JOBS) --dist worksteal tests lib/nonholonomic --ignore=tests/test_html_edition.py
	$(BIN)/python scripts/build_html.py --executed build/executed --out build/html
	$(BIN)/python -m pytest -o addopts="-p no:cacheprovider" tests/test_html_edition.py

lint: $(STAMP)
	$(BIN)/ruff check lib tests benchmarks notebooks

clean:
	rm -rf $(VENV) build test-artifacts .pytest_cache

# The edition without the other tests: execute every notebook once (the same nbmake run as make test),
# then convert.
html: $(STAMP)
	rm -rf build/executed build/html
	$(BIN)/python -m pytest -n $(JOBS) --dist worksteal -o addopts="-p no:cacheprovider" --nbmake --nbmake-timeout=300 notebooks
	$(BIN)/python scripts/build_html.py --executed build/executed --out build/html
	@echo "open build/html/index.html"
