# dmpvalve: the two commands of the README, and their parts.
#   make run    set up, build, run the main job, write results/ with plots
#   make test   set up, build, run every test (ctest, pytest, lmp decks)
PY      := /usr/bin/python3
BUILD   := build
CACHE   := $(or $(DMPVALVE_CACHE),$(HOME)/.cache/dmpvalve)
# the second host: LAMMPS 4 Feb 2025 (Debian trixie's source), what clusters run
BUILD25 := build-2025
L25_SRC := $(CACHE)/lammps-2025
L25_BIN := $(CACHE)/lammps-2025-build
RESULTS := results
# the cores this process may use; nproc alone would answer OMP_NUM_THREADS, which MPI users
# set to 1 (make run would then start one rank)
NPROC   := $(shell env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)
export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export OMP_NUM_THREADS := 1

.PHONY: all setup build peer host-2025 build-2025 lint test test-unit test-python test-2025 test-unit-2025 test-python-2025 run run-quick sweep sweep-draws sweep-contrast sweep-viscous sweep-ab2 sweep-timing sweep-steps sweep-report validation bench bench-valve convergence clean format format-check

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: setup $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j$(NPROC)

# LAMMPS with the SPH and PLUGIN packages from the same source: the peer of
# the benchmarks and the host of the 'plugin load' test (cached, ~5 min once)
peer: setup
	@bash bench/build_peer.sh >/dev/null

# LAMMPS 4 Feb 2025 with PLUGIN, PYTHON, MOLECULE, EXTRA-PAIR and SPH, from Debian
# trixie's source package (checked against its Sources index, Debian patches applied),
# cached like the peer (~15 min once), and the plugin and unit tests built against it
host-2025: setup
	@bash scripts/build_lammps_2025.sh >/dev/null

$(BUILD25)/CMakeCache.txt: | host-2025
	cmake -S . -B $(BUILD25) -DCMAKE_BUILD_TYPE=Release -DLAMMPS_SOURCE_DIR=$(L25_SRC) \
	    -DLAMMPS_LIBRARY=$(L25_BIN)/liblammps.so

build-2025: host-2025 $(BUILD25)/CMakeCache.txt
	cmake --build $(BUILD25) -j$(NPROC)

test-unit: build
	cd $(BUILD) && ctest --output-on-failure

# the Python lint (Debian's pyflakes: unused imports and variables, undefined names)
PYTHON_SOURCES := dmpvalve geometry analysis bench tests/python inputs/include
lint: setup
	$(PY) -m pyflakes $(PYTHON_SOURCES)

test-python: build peer
	$(PY) -m pytest -q tests/python

# the same unit tests and pytest suite with LAMMPS 2025's lmp, liblammps and Python
# module, and the plugin of build-2025 (tests/python/conftest.py: DMPVALVE_LMP)
ENV_2025 := DMPVALVE_LMP=$(L25_BIN)/lmp DMPVALVE_PLUGIN=$(abspath $(BUILD25))/dmpvalveplugin.so \
            PYTHONPATH=$(L25_SRC)/python
test-unit-2025: build-2025
	cd $(BUILD25) && ctest --output-on-failure

test-python-2025: build build-2025
	$(ENV_2025) $(PY) -m pytest -q tests/python

test-2025: test-unit-2025 test-python-2025

test: lint format-check test-unit test-python test-unit-2025 test-python-2025

# The main job: the valve scene (inputs/valve.in, small preset, one
# contraction cycle of 3 s) on all cores, then its figures (velocity field,
# leaflet gaps, flow rate, agglomerates). About 5 minutes on 2 idle cores (the run 204 s);
# RUN_ARGS adds lmp -var options, e.g. RUN_ARGS="-var time 15 -var eps 1e-7".
# run-quick: the tiny preset, one cycle (about 3 minutes at the 1-core rate).
# Both rerun into their own results folder: -var overwrite yes replaces the last run's
# outputs there (the deck refuses a fresh run over them otherwise).
RUN_ARGS ?=
run: build
	@mkdir -p $(RESULTS)/valve
	mpirun --oversubscribe -np $(NPROC) lmp -in inputs/valve.in -var preset small \
	    -var out $(RESULTS)/valve -log $(RESULTS)/valve/log.lammps $(RUN_ARGS) -var overwrite yes
	$(PY) -m analysis.valve_plots $(RESULTS)/valve

run-quick: build
	@mkdir -p $(RESULTS)/valve-quick
	mpirun --oversubscribe -np $(NPROC) lmp -in inputs/valve.in -var preset tiny \
	    -var out $(RESULTS)/valve-quick -log $(RESULTS)/valve-quick/log.lammps $(RUN_ARGS) \
	    -var overwrite yes
	$(PY) -m analysis.valve_plots $(RESULTS)/valve-quick

# The reproduction of the paper's eps sweep (doc/sweep.md): the shipped default
# scene (small, the mixed damping reading, density predict at 0.0625 h/c0), 15 s per
# eps, the paper's eight eps, two runs at a time on one rank each (about 2 h 30 min on
# 2 cores). The dumps go to results/sweep; each finished run's small outputs and the
# report (Figs. 3-6, report.md) to bench/results/sweep/main, which is committed: the
# sweep resumes from what that folder holds, on any machine. SWEEP_ARGS adds options of
# analysis.sweep. sweep-draws, sweep-contrast and sweep-viscous run the report's other
# parts (the second draw, the eps_wall contrast with two draws, the other damping
# reading), about 30 min per run on one core, into the same folder; sweep-ab2 the sweep
# at density ab2, 0.125 h/c0 (76.5 min, sweep-timing), its draws, report and sweep-steps
# (every observable against the default's, doc/fix_dmp_sph.md); sweep-report redoes the
# report from the committed folders alone. Every part is pinned to its step.
SWEEP_ARGS ?=
SWEEP_KEEP = bench/results/sweep
SWEEP_RUN = --preset small --time 15 --nframes 150 --jobs $(NPROC) --np 1
SWEEP_PREDICT = --var density=predict --var cfl=0.0625
SWEEP_AB2 = --var density=ab2 --var cfl=0.125
# the eps of the second draws and of the contrast: 1e-6 J and the eps just above the onset
SWEEP_NOISE_EPS ?= 1e-6 1e-9
sweep: build
	$(PY) -m analysis.sweep --out $(RESULTS)/sweep --keep $(SWEEP_KEEP)/main $(SWEEP_RUN) \
	    $(SWEEP_PREDICT) $(SWEEP_ARGS)

# ab2's kept sweep: ab2-corrected since its corrector was mended (24 Dec 2026); ab2 and
# ab2-seed2 hold the first corrector's (SWEEP_AB2_KEEP=ab2 redoes their tables)
SWEEP_AB2_KEEP ?= ab2-corrected
sweep-ab2: build
	$(PY) -m analysis.sweep --out $(RESULTS)/sweep-ab2 --keep $(SWEEP_KEEP)/$(SWEEP_AB2_KEEP) \
	    $(SWEEP_RUN) $(SWEEP_AB2) --no-report $(SWEEP_ARGS)
	$(PY) -m analysis.sweep --out $(RESULTS)/sweep-ab2-seed2 \
	    --keep $(SWEEP_KEEP)/$(SWEEP_AB2_KEEP)-seed2 $(SWEEP_RUN) $(SWEEP_AB2) --seed 2 \
	    --eps $(SWEEP_NOISE_EPS) 2e-5 --no-report $(SWEEP_ARGS)
	$(PY) -m analysis.sweep_report $(SWEEP_KEEP)/$(SWEEP_AB2_KEEP) \
	    --draws $(SWEEP_KEEP)/$(SWEEP_AB2_KEEP)-seed2 --compare predict=$(SWEEP_KEEP)/main
	$(MAKE) sweep-steps

# the default step's eight runs again, into a folder of their own: the sweep's wall time on
# this machine (bench/results/sweep/ab2-timed, 24 Dec 2026: 76.5 min after the dmp/fsi and
# spring speed-ups; its series ab2-corrected's byte for byte, which the loop below checks:
# another CPU or build may pick another SIMD path and part at round-off). It resumes from
# the folder like every sweep, so a complete one runs nothing: time afresh into a new one,
# make sweep-timing SWEEP_TIMING_KEEP=ab2-timed-2
SWEEP_TIMING_KEEP ?= ab2-timed
sweep-timing: build
	$(PY) -m analysis.sweep --out $(RESULTS)/$(SWEEP_TIMING_KEEP) \
	    --keep $(SWEEP_KEEP)/$(SWEEP_TIMING_KEEP) $(SWEEP_RUN) $(SWEEP_AB2) --no-report $(SWEEP_ARGS)
	@$(PY) -c "import sys; from analysis.sweep_keep import kept_wall; \
	  print(f'the eight runs: {kept_wall(sys.argv[1]) / 60:.1f} min (summed over pieces)')" \
	  $(SWEEP_KEEP)/$(SWEEP_TIMING_KEEP)
	@for d in $(SWEEP_KEEP)/$(SWEEP_TIMING_KEEP)/eps_*; do \
	  e=$$(basename $$d); \
	  if diff -rq --exclude=done.json $$d $(SWEEP_KEEP)/ab2-corrected/$$e >/dev/null; then \
	    echo "$$e: the kept series are ab2-corrected's, byte for byte"; \
	  else echo "$$e: differs from ab2-corrected (diff -r shows where)"; fi; \
	done

# every observable of a run, ab2's step against the default's, at the three eps both
# sweeps drew twice: bench/results/sweep/ab2-compare-corrected/EPS (ab2-compare: the
# first corrector's, SWEEP_AB2_KEEP=ab2)
sweep-steps:
	@for e in 1e-06 1e-09 2e-05; do \
	  $(PY) -m bench.valve_compare --ref predict-0.0625 --times 3 7.5 12.5 \
	    --run predict-0.0625=$(SWEEP_KEEP)/main/eps_$$e --run predict-0.0625=$(SWEEP_KEEP)/seed2/eps_$$e \
	    --run ab2-0.125=$(SWEEP_KEEP)/$(SWEEP_AB2_KEEP)/eps_$$e \
	    --run ab2-0.125=$(SWEEP_KEEP)/$(SWEEP_AB2_KEEP)-seed2/eps_$$e \
	    --out $(SWEEP_KEEP)/$(SWEEP_AB2_KEEP:ab2%=ab2-compare%)/$$e \
	    || exit 1; \
	done

sweep-draws: build
	$(PY) -m analysis.sweep --out $(RESULTS)/sweep-seed2 --keep $(SWEEP_KEEP)/seed2 \
	    $(SWEEP_RUN) $(SWEEP_PREDICT) --seed 2 --eps $(SWEEP_NOISE_EPS) 2e-5 --no-report $(SWEEP_ARGS)

sweep-contrast: build
	$(PY) -m bench.eps_wall_contrast --preset small --time 15 --nframes 150 --jobs $(NPROC) \
	    --eps $(SWEEP_NOISE_EPS) --window last-cycle --out $(RESULTS)/eps-wall-contrast \
	    --keep $(SWEEP_KEEP) $(SWEEP_PREDICT)

sweep-viscous: build
	$(PY) -m analysis.sweep --out $(RESULTS)/sweep-viscous --keep $(SWEEP_KEEP)/viscous \
	    $(SWEEP_RUN) $(SWEEP_PREDICT) --var damping=viscous --eps 1e-16 1e-8 1e-6 --no-report \
	    $(SWEEP_ARGS)

sweep-report:
	$(PY) -m analysis.sweep_report $(SWEEP_KEEP)/main \
	    $(if $(wildcard $(SWEEP_KEEP)/seed2/sweep.json),--draws $(SWEEP_KEEP)/seed2) \
	    $(if $(wildcard $(SWEEP_KEEP)/eps-wall-s1/sweep.json),--compare eps_wall=$(SWEEP_KEEP)/eps-wall-s1) \
	    $(if $(wildcard $(SWEEP_KEEP)/viscous/sweep.json),--compare viscous=$(SWEEP_KEEP)/viscous) \
	    $(if $(wildcard $(SWEEP_KEEP)/ab2/sweep.json),--compare ab2-first=$(SWEEP_KEEP)/ab2) \
	    $(if $(wildcard $(SWEEP_KEEP)/ab2-corrected/sweep.json),--compare ab2=$(SWEEP_KEEP)/ab2-corrected)

# The validation profile plot (the first main job): Poiseuille start-up at
# three resolutions against the series solution.
validation: build
	@mkdir -p $(RESULTS)/poiseuille
	@for r in 10 20 40; do \
	  echo "[validation] Poiseuille start-up, L/dx = $$r"; \
	  lmp -in inputs/validation/poiseuille.in -var res $$r -var out $(RESULTS)/poiseuille \
	      -log $(RESULTS)/poiseuille/log.res$$r.lammps -screen none || exit 1; \
	  grep "^POISEUILLE" $(RESULTS)/poiseuille/log.res$$r.lammps | tail -n 1; \
	done
	$(PY) -m analysis.plot_channel poiseuille $(RESULTS)/poiseuille --res 10 20 40

bench: build peer
	$(PY) -m bench.sph_throughput --out $(RESULTS)/bench
	$(PY) -m bench.valve_speed_error --out $(RESULTS)/bench-valve --repeats 2
	$(PY) -m bench.valve_scaling --out $(RESULTS)/bench-scaling

# speed against error and scaling of the valve only (~25 min on 2 cores)
bench-valve: build
	$(PY) -m bench.valve_speed_error --out $(RESULTS)/bench-valve --repeats 2
	$(PY) -m bench.valve_scaling --out $(RESULTS)/bench-scaling

# the valve's convergence with dx (doc/scaling.md): tiny, small, medium over the first
# contraction half-cycle on 2 ranks each (~1 h); CONVERGENCE_ARGS="--presets tiny small medium
# paper --limit paper=0.3" adds the paper preset's first 0.3 s
CONVERGENCE_ARGS ?=
convergence: build
	$(PY) -m bench.valve_convergence --out $(RESULTS)/convergence $(CONVERGENCE_ARGS)

# the C++ style (.clang-format: LAMMPS's); format-check fails on any file format would change.
# Pinned to Debian bookworm's clang-format 14 (scripts/setup.sh): versions format differently
CLANG_FORMAT := clang-format-14
CXX_SOURCES := $(wildcard src-plugin/*.cpp src-plugin/*.h tests/unit/*.cpp tests/unit/*.h)
format:
	$(CLANG_FORMAT) -i $(CXX_SOURCES)

format-check: setup
	$(CLANG_FORMAT) --dry-run --Werror $(CXX_SOURCES)

clean:
	rm -rf $(BUILD) $(BUILD25) $(RESULTS)
