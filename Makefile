# Every target that needs the virtual environment creates it first (`make setup` is implied).
VENV    ?= .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed-stamp
# MuJoCo and dm_control look for a display otherwise; nothing here renders.
export MUJOCO_GL ?= disable

.PHONY: setup test test-slow lint bench reproduce clean

setup: $(STAMP)

# torch first, from its exact pin: a looser requirement would pull a multi-GB CUDA build.
$(STAMP): pyproject.toml constraints.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test,bench,cluster]'
	touch $(STAMP)

# One pytest worker per core (pytest-xdist): each test writes only under its own tmp_path,
# so they run in any order and any process.
test: $(STAMP)
	$(VENV)/bin/pytest -q -n auto

test-slow: $(STAMP)
	$(VENV)/bin/pytest -q -m slow

# ruff, then the import contracts of pyproject.toml (layers; no omegaconf below the config).
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/lint-imports

bench: $(STAMP)
	$(PY) bench/run.py

# The main job on its default (quick) profile: Fig. 3 (the panels whose tasks exist).
reproduce: $(STAMP)
	$(VENV)/bin/acnoise reproduce fig3 profile=quick

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
