# The whole set-up on a fresh machine is one of these two commands (each builds what it needs):
#   make train   -- train the default experiment (deploy/configs/laptop.yaml) on a local, embedded Ray
#   make test    -- install the Debian packages the tests need, then run the whole test suite
#   (make test-fast runs the unit tier alone: no Debian packages, no Ray)
#   make lint    -- the static checks test and test-fast also run: ruff, ruff format, the import contracts, mypy
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed
CONFIG ?= laptop
ARGS ?=

.PHONY: train test test-fast lint bench venv
FAST := not slow and not ray and not ros and not firmware and not browser
CONSTRAINTS := deploy/constraints-dev.txt

$(STAMP): pyproject.toml $(CONSTRAINTS)
	test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q "torch==2.13.0"
	$(VENV)/bin/pip install -q -c $(CONSTRAINTS) -e ".[dev,bench]"
	touch $(STAMP)

venv: $(STAMP)

train: $(STAMP)
	$(VENV)/bin/tether train --config $(CONFIG) $(ARGS)

# ruff, then the format, the import contracts (pyproject [tool.importlinter]) and the types ([tool.mypy])
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/lint-imports
	$(VENV)/bin/mypy

test: $(STAMP)
	bash deploy/install_system_deps.sh
	$(MAKE) lint
	$(VENV)/bin/pytest -q -ra $(ARGS)

# the unit tier: no Debian packages, no Ray, no firmware; a couple of minutes
test-fast: lint
	$(VENV)/bin/pytest -q -ra -m "$(FAST)" $(ARGS)

bench: $(STAMP)
	$(VENV)/bin/tether bench core
	$(VENV)/bin/tether bench learner
	$(VENV)/bin/tether bench learning
	$(VENV)/bin/python -m deploy.bench.mav_env
	$(VENV)/bin/python -m deploy.bench.ship_env

# mutation testing (mutmut) of the modules in pyproject's [tool.mutmut] only_mutate: a score per module; a survivor
# judged equivalent is listed, with its reason, in tests/mutation_equivalents.txt.
# OMP_NUM_THREADS=1: a forked mutant inherits torch's thread pool and hangs in it (fused Adam) without it.
# ARGS narrows it, e.g. ARGS='--max-children 1 "hardware_actor.safety*"'
.PHONY: mutation
mutation: $(STAMP)
	OMP_NUM_THREADS=1 $(VENV)/bin/mutmut run $(ARGS)
	$(VENV)/bin/mutmut results --all true | $(VENV)/bin/python tests/mutation_score.py tests/mutation_equivalents.txt
