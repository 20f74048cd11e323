# chainslit developer entry points. `make test` and `make serve` set up .venv first.
VENV   := .venv
PYTHON := $(VENV)/bin/python
PIP    := $(VENV)/bin/pip
CLI    := $(VENV)/bin/chainslit
STAMP  := $(VENV)/.stamp

.PHONY: setup test lint wheel-smoke serve bench figures clean

# Re-install only when the venv is missing or pyproject.toml / constraints.txt changed.
setup: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	@echo "make: setting up $(VENV) (first time on a machine: installs chainslit and its dependencies, 1-3 minutes)"
	@test -x $(PYTHON) || python3 -m venv $(VENV)
	$(PIP) install --disable-pip-version-check -q -c constraints.txt -e '.[dashboard,test,lint]'
	@touch $(STAMP)
	@echo "make: $(VENV) is ready"

test: setup
	$(PYTHON) -m pytest -q

# ruff: pyflakes, pycodestyle and import order (configured in pyproject.toml).
lint: setup
	$(VENV)/bin/ruff check .

# Build the wheel, install it into a fresh venv outside the checkout, run the CLI there.
wheel-smoke: setup
	.ci/wheel-smoke

# The dashboard on http://127.0.0.1:5006 (override: make serve PORT=5007 ADDRESS=0.0.0.0;
# make serve TOLERANCE=1e-4 starts with that measured-error tolerance).
serve: setup
	$(CLI) serve --port $(or $(PORT),5006) --address $(or $(ADDRESS),127.0.0.1)$(if $(TOLERANCE), --tolerance $(TOLERANCE))

bench: setup
	$(CLI) bench --quick --out bench-out

# Every paper figure (Figs. 1-19, Table I) into figures-out/, and the gallery docs/figures.md.
figures: setup
	$(CLI) figures all --out figures-out --gallery docs

# Removes build and run outputs and caches; keeps .venv (delete it by hand to rebuild it).
clean:
	rm -rf build dist bench-out out .pytest_cache *.egg-info
	find . -path ./$(VENV) -prune -o \( -name __pycache__ -o -name '*.nbi' -o -name '*.nbc' \) -print0 \
		| xargs -0 rm -rf
