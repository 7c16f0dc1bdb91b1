# vdlab: `make run` starts the main job, `make test` runs the whole suite.
# Both create the virtual environment in .venv when it is missing.

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
COMPILED := $(VENV)/.compiled
# the compiled model is cached per version of the sources: compile it again ahead when one changes
SOURCES := $(shell find src/vdlab -name '*.py' 2>/dev/null)

.PHONY: run test test-long fuzz bench docs clean

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test,docs]"
	command -v chromium >/dev/null || (apt-get update -qq && apt-get install -y -qq chromium >/dev/null)
	touch $(STAMP)

# compile the model at set-up time, so that the first run in the app or the tests does not wait for it
$(COMPILED): $(STAMP) $(SOURCES)
	$(BIN)/vdlab compile
	touch $(COMPILED)

run: $(COMPILED)
	$(BIN)/vdlab app --host 127.0.0.1 --port 8050

# TEST_WORKERS=2: the suite on two processes (pytest-xdist), in the groups that tests/conftest.py gives them;
# not yet the default: a run on a loaded 2-core machine timed out in browser tests
TEST_WORKERS ?= 1
PARALLEL := $(if $(filter-out 1,$(TEST_WORKERS)),-n $(TEST_WORKERS) --dist loadgroup --no-loadscope-reorder)
test: $(COMPILED)
	$(BIN)/python -m pytest $(PARALLEL)

# the cases that make test leaves out (marker long): more cases of a point it proves with one
test-long: $(COMPILED)
	$(BIN)/python -m pytest -m long

# the fuzz campaigns (readers, CLI, app callbacks) and the property tests, each for longer than make test gives them
fuzz: $(STAMP)
	VDLAB_FUZZ_SECONDS=600 VDLAB_PROPERTY_SCALE=20 $(BIN)/python -m pytest tests/fuzz tests/properties

docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

bench: $(STAMP)
	for f in benchmarks/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) build site *.egg-info src/*.egg-info .pytest_cache
