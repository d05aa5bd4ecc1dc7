PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
N ?= 2000
PROGRAMS ?= 500
OUT ?= demo-out
EXTRAS := dev,bench,progress,robots,rosbags,examples,distributed,docs

.PHONY: test lint typecheck pytest docs demo bench bench-speed bench-quick fuzz space clean mutate

$(STAMP): pyproject.toml setup.py src/pathstop/_ali_c.c
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	# uv resolves and installs the same versions as pip in a third of the time; pip if uv fails
	$(PY) -m pip install --quiet uv && $(PY) -m uv pip install --quiet --python $(PY) -e '.[$(EXTRAS)]' \
		|| $(PY) -m pip install --quiet -e '.[$(EXTRAS)]'
	touch $(STAMP)

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests benchmarks examples docs
	$(VENV)/bin/ruff format --check src tests benchmarks examples docs

typecheck: $(STAMP)
	$(VENV)/bin/mypy

pytest: $(STAMP)
	$(PY) -m pytest -q -n 2 -m "not sweep"  # two processes: the machine CI runs on has two cores

# The docs site (mkdocs.yml) into site/, warnings as errors; the API reference is generated
# from the package by docs/gen_reference.py. (Not --quiet: it hides the warnings --strict counts.)
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 DISABLE_MKDOCS_2_WARNING=true $(VENV)/bin/mkdocs build --strict

test: lint typecheck pytest docs

demo: $(STAMP)
	$(PY) -m pathstop demo --out $(OUT)

bench: $(STAMP)
	$(PY) -m benchmarks.run

bench-speed: $(STAMP)
	$(PY) -m benchmarks.speed  # 10,000 speed-event sequences on the corpus, about 52 min
	$(PY) -m benchmarks.speed_timing  # the cost of a cycle, one process, about a minute

bench-quick: $(STAMP)
	$(PY) -m benchmarks.run --quick

fuzz: $(STAMP)
	$(PY) -m pytest -q -n 2 -m sweep  # the longer lockstep sweeps of the compiled core
	$(PY) -m benchmarks.fuzz --cases $(N)

space: $(STAMP)
	$(PY) -m benchmarks.space --programs $(PROGRAMS) --json benchmarks/results/space.json

clean:
	rm -rf $(VENV) build dist site *.egg-info .pytest_cache .mypy_cache .ruff_cache

# Mutation testing of the verdict modules ([tool.mutmut] in pyproject.toml); not part of `make
# test` or CI. Writes the score and the surviving mutants between the markers of
# benchmarks/results/mutation.md, keeping the hand-written classification around them.
MUTATE_JOBS ?= 2
mutate: $(STAMP)
	$(PY) -m pip install --quiet 'mutmut>=3.10,<4'  # the `mutate` extra
	rm -rf build/mutants && mkdir -p build
	start=$$(date +%s); \
	$(VENV)/bin/mutmut run --max-children $(MUTATE_JOBS) > build/mutate.log 2>&1 \
	  || { tail -c 2000 build/mutate.log; exit 1; }; \
	$(PY) -m benchmarks.mutation_report benchmarks/results/mutation.md $(VENV)/bin/mutmut $$(( $$(date +%s) - start ))
