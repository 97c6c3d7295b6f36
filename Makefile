# granshock: two commands set everything up on a fresh machine.
#   make test   create .venv, install granshock with its test extra, run the tests
#   make demo   create .venv, install, run the main job: the smoke sweep, the
#               crystal runs of Fig. 3, one run with particle frames (the movie)
#               and their report
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-test

.PHONY: test test-portable demo validate bench bench-large lint install clean clean-cache sweep-smoke fig5 fig5-3d accuracy extremes docs minimisers

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test,lint]"
	touch $@

install: $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q

# The reproducibility and stored-data tests (marker portable) again under other
# CPUs' kernels, so that an assertion that holds only with this machine's kernels
# fails here and not on a newcomer's (docs/reproducibility.md). Pass 1: OpenBLAS's
# Haswell (AVX2) kernels; pass 2, an AVX-only CPU: OpenBLAS's Sandybridge kernels
# and numpy without its AVX2/AVX-512 loops. tests.kernels fails a pass whose
# kernels were not switched. On a CPU without AVX2 (Haswell kernels would not run):
# PORTABLE_PASS1=Prescott. PORTABLE_NUMBA_CPU=generic also compiles Numba for a
# generic x86-64 in pass 2 (measured: the same bits, for a minute of compiling).
PORTABLE_PASS1 ?= Haswell
PORTABLE_NUMBA_CPU ?=
PORTABLE_OLD_CPU := OPENBLAS_CORETYPE=Sandybridge \
	NPY_DISABLE_CPU_FEATURES="X86_V3 X86_V4 AVX512_ICL AVX512_SPR" \
	$(if $(PORTABLE_NUMBA_CPU),NUMBA_CPU_NAME=$(PORTABLE_NUMBA_CPU))
PORTABLE_TESTS := -m pytest -q -m "portable and not slow"
test-portable: $(STAMP)
	OPENBLAS_CORETYPE=$(PORTABLE_PASS1) $(BIN)/python -m tests.kernels
	OPENBLAS_CORETYPE=$(PORTABLE_PASS1) $(BIN)/python $(PORTABLE_TESTS)
	$(PORTABLE_OLD_CPU) $(BIN)/python -m tests.kernels
	$(PORTABLE_OLD_CPU) $(BIN)/python $(PORTABLE_TESTS)

VSTAMP := $(VENV)/.installed-validate
$(VSTAMP): pyproject.toml | $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,lint,validate]"
	touch $@

validate: $(STAMP) $(VSTAMP)
	$(BIN)/python -m pytest -q -m slow

demo: sweep-smoke
	$(BIN)/granshock sweep configs/sweep_crystal.yaml -o results/sweep_crystal
	$(BIN)/granshock shock configs/shock_movie.yaml -o results/shock_movie.h5 -q --json \
		--force > results/shock_movie.json
	$(BIN)/granshock report results/sweep_smoke results/sweep_crystal results/shock_movie.h5 \
		-o results/demo_report --force
	@echo "report: $(CURDIR)/results/demo_report/report.html"

sweep-smoke: $(STAMP)
	$(BIN)/granshock sweep configs/sweep_smoke.yaml -o results/sweep_smoke

# The paper's Fig. 5 at its scale (180 runs at N = 10^4); the wall time goes to
# benchmarks/results/fig5.json.
fig5: $(STAMP)
	$(BIN)/python -m benchmarks.fig5 results/sweep_fig5
	$(BIN)/granshock report results/sweep_fig5 -o results/sweep_fig5/report --force
	@echo "report: $(CURDIR)/results/sweep_fig5/report/report.html"

# The 3D master curve (issue 25): 90 runs at N = 2 x 10^4 spheres; the wall time
# goes to benchmarks/results/fig5_3d.json. The dry run prices it at about 3.3 h
# on this machine's 2 cores (the sphere packings dominate).
fig5-3d: $(STAMP)
	$(BIN)/python -m benchmarks.fig5 results/sweep_3d --config configs/sweep_3d.yaml \
		--name fig5_3d --target-minutes 90
	$(BIN)/granshock report results/sweep_3d -o results/sweep_3d/report --force
	@echo "report: $(CURDIR)/results/sweep_3d/report/report.html"

# Speed against accuracy: presets and a converged reference on weak and strong
# shocks, convergence in dt, finite size, force tolerance (about 40 minutes).
accuracy: $(STAMP)
	$(BIN)/python -m benchmarks.accuracy

# Stability at the extremes: the grid of tests/validation/extremes.py (every point runs
# cleanly or is refused), the admitted (delta0, u_P) envelope figure
# (benchmarks/results/extremes_envelope.png), and the near-jamming cost of the
# default protocol (benchmarks/results/near_jamming.json); about 15 minutes, one core.
extremes: $(STAMP)
	NUMBA_NUM_THREADS=1 $(BIN)/python -m tests.validation.extremes
	NUMBA_NUM_THREADS=1 $(BIN)/python -m benchmarks.near_jamming

# The reference engines (LAMMPS, jax-md) live in their own environment: their
# pins (jax, mpich, ...) must not leak into granshock's.
REF_VENV  := .venv-ref
REF_STAMP := $(REF_VENV)/.installed
$(REF_STAMP): benchmarks/reference/requirements-reference.txt
	$(PYTHON) -m venv $(REF_VENV)
	$(REF_VENV)/bin/python -m pip install --quiet -r benchmarks/reference/requirements-reference.txt
	touch $@

# Candidate minimisers on saved states of the packing protocol (docs/performance.md):
# builds the snapshots it lacks (minutes each at N = 10^4, delta0 = 1e-5), skips
# what benchmarks/results/minimisers.json already holds; one thread.
minimisers: $(STAMP)
	NUMBA_NUM_THREADS=1 $(BIN)/python -m benchmarks.minimisers.run --make

bench: $(STAMP) $(REF_STAMP)
	$(BIN)/python -m benchmarks.run

# N = 10^6 end to end: pack, then one strong shock to the far wall, each stage's
# wall time and peak memory in benchmarks/results/large.json (hours at 10^6 today:
# see the README; LARGE_N=100000 for a smaller run, large_100000.json; the shock
# alone at 10^6 on copies of a 10^5 packing: python -m benchmarks.bench_large
# --tile-from 100000).
LARGE_N ?= 1000000
bench-large: $(STAMP)
	$(BIN)/python -m benchmarks.bench_large --n $(LARGE_N)

# The documentation site (docs/, mkdocs.yml): built strictly into results/site, the
# reference pages generated from the code by docs/hooks.py (preview while editing:
# .venv/bin/python -m mkdocs serve).
docs: $(STAMP)
	$(BIN)/python -m mkdocs build --strict

# ruff, and the layers rule of ARCHITECTURE.md (import-linter; also a test)
lint: $(STAMP)
	$(BIN)/ruff check granshock_cli tests benchmarks
	$(BIN)/lint-imports

# Numba caches compiled kernels next to the sources; its cache key does not see
# edits to inlined helpers in other files, so clear it after changing md/.
clean-cache:
	find granshock_cli -name '*.nbi' -delete -o -name '*.nbc' -delete
	find granshock_cli -type d -name 'granshock-*' -prune -exec rm -rf {} +

clean: clean-cache
	rm -rf $(VENV) .pytest_cache .hypothesis
