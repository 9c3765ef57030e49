# The two commands a newcomer needs (see README.md). Each sets up its own environment.
PYTHON ?= python3.11
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out
export MUJOCO_GL ?= egl

.PHONY: demo test test-fast lint lint-imports bench clean browser kernels

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null || { echo "need $(PYTHON) on PATH (or run: make PYTHON=/path/to/python3.11)"; exit 1; }
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

RRS := $(VENV)/bin/rrs
# Test processes: each family of session fixtures (tests/conftest.py) stays in one of them.
PYTEST_WORKERS ?= 2
#: Worker processes recording `make demo`'s episodes (the same bytes for any count)
DEMO_WORKERS ?= 2
PYTEST := $(PY) -m pytest -q -n $(PYTEST_WORKERS) --dist loadgroup

## demo: the main job on the embedded default: scripted MuJoCo demos -> annotate -> RRS augment
##       -> validate (with physics replay of a sample) -> pictures of a few retarget label sets
demo: $(STAMP) kernels
	mkdir -p $(OUT)
	$(RRS) demo-data --out $(OUT)/demo --episodes 6 --seed 0 --resolution 128 --overwrite \
		--workers $(DEMO_WORKERS) --json $(OUT)/demo-data.json
	$(RRS) annotate $(OUT)/demo --out $(OUT)/demo_labelled --registry tabletop --overwrite \
		--quiet --json $(OUT)/annotate.json
	$(RRS) augment $(OUT)/demo_labelled --out $(OUT)/demo_rrs --method rrs --overwrite \
		--quiet --json $(OUT)/augment.json
	$(RRS) validate $(OUT)/demo_rrs --replay 30 --json $(OUT)/validate.json
	$(RRS) inspect-rrs $(OUT)/demo_rrs --out $(OUT)/inspect_rrs --count 4
	$(RRS) inspect $(OUT)/demo_rrs --episode 2 --out $(OUT)/inspect --frames 40 120 200
	@echo "demo done: datasets and pictures under $(OUT)/ (summaries: $(OUT)/*.json)"

## test: the layer contracts, then the whole offline test suite (both tiers)
test: $(STAMP) lint-imports browser kernels
	$(PYTEST)

## browser: Debian's chromium and chromium-driver for the dashboard's browser tests, installed
##          when missing (as root, or with password-less sudo); else they are skipped, and said so
browser:
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { \
	  if [ "$$(id -u)" -eq 0 ]; then s=""; elif sudo -n true 2>/dev/null; then s="sudo -n"; \
	  else s=no; fi; \
	  if [ "$$s" != no ] && command -v apt-get >/dev/null; then \
	    echo "installing chromium and chromium-driver for the browser tests"; \
	    $$s apt-get update -qq && $$s env DEBIAN_FRONTEND=noninteractive \
	      apt-get install -y -qq chromium chromium-driver || true; fi; \
	  command -v chromedriver >/dev/null || \
	    echo "WARNING: no chromium / chromedriver: the browser tests will be SKIPPED"; }

## test-fast: the layer contracts and the unit tier (no test marked slow), under 2 minutes
test-fast: $(STAMP) lint-imports kernels
	$(PYTEST) -m "not slow"

## kernels: compile the numba kernels once (about 20 s after an install; then cached), so
##          the test processes load them instead of each compiling its own
kernels: $(STAMP)
	$(PY) -m rrs.core.kernels

## lint-imports: the import-linter contracts of pyproject.toml (the layers, one direction)
lint-imports: $(STAMP)
	$(VENV)/bin/lint-imports --no-logo --no-cache

lint: $(STAMP) lint-imports
	$(VENV)/bin/ruff check .
	$(VENV)/bin/mypy rrs dataset_tools annotators validators rain_model examples

bench: $(STAMP)
	$(PY) benchmarks/bench_demo_data.py
	$(PY) benchmarks/bench_rrs_core.py

clean:
	rm -rf $(OUT) .pytest_cache .mypy_cache .ruff_cache
