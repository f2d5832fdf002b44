# The two commands of the README. Both create .venv if missing and install what they need.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

export SDL_VIDEODRIVER ?= dummy

.PHONY: install quickstart test lint type benchmark clean docs

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	# the CPU build on this machine's disk first, so nothing pulls a multi-GB CUDA build
	$(PY) -m pip install --quiet --no-compile torch==2.13.0
	$(PY) -m pip install --quiet --no-compile -e ".[render,robotics,metaworld,minari,tune,test]"
	# byte-compile on every core: pip compiles one file at a time (~70 s of CPU for these 15 000
	# files). Skip the one file that is not Python 3.11 (torch's py312 test helper; pip skips it
	# too); any other file that does not compile fails the install.
	$(PY) -m compileall -qq -j 0 -x 'py312_intrinsics\.py$$' $(VENV)/lib > /dev/null
	touch $(STAMP)

install: $(STAMP)

quickstart: $(STAMP)
	$(VENV)/bin/sb3-demos quickstart

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

type: $(STAMP)
	$(VENV)/bin/mypy

test: lint type
	$(VENV)/bin/pytest -n 2 --durations=40 --doctest-modules sb3_demos_envs tests

clean:
	rm -rf $(VENV) logs demos .pytest_cache .mypy_cache docs/_build

# the documentation (guides + API reference from the docstrings); warnings are errors
DOCS_STAMP := $(VENV)/.docs-installed
$(DOCS_STAMP): $(STAMP)
	$(PY) -m pip install --quiet --no-compile -e ".[docs]"
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(VENV)/bin/sphinx-build -E -W --keep-going -q -b html docs docs/_build/html
