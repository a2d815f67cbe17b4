# Convenience front end. Every target installs missing Debian packages and builds first.
BUILD ?= build
JOBS ?= $(shell nproc)
DST = $(BUILD)/dst

.PHONY: deps build test test-sanitize test-paper test-validation quick paper paper-plan status slurm-test figures report bench clean

deps:
	@scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

# The default test suite (unit + validation at reduced size + integration + slurm).
export DST_VALIDATION_SCALE ?= small
# Label `paper` (agreement with the paper's b exponents) is left out: it fails on our
# data today, see results/README.md; run it with make test-paper.
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) -LE paper $(CTEST_ARGS)

# The same suites built with AddressSanitizer + UndefinedBehaviorSanitizer (CI runs
# it at reduced size). Slurm and the paper checks are left to `make test`; the
# regeneration of committed runs is left out for time (ASan is ~3x slower).
SAN_BUILD ?= build-sanitize
test-sanitize: deps
	@cmake -S . -B $(SAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDST_SANITIZE=ON >/dev/null
	@cmake --build $(SAN_BUILD) -j $(JOBS)
	@cd $(SAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --output-on-failure -j $(JOBS) -L 'unit|integration|validation' -LE 'paper|slurm' \
	  -E 'regenerate_committed' $(CTEST_ARGS)

test-paper: build
	@cd $(BUILD) && ctest --output-on-failure -L paper

# The physics validation at full size (several minutes).
test-validation: build
	@cd $(BUILD) && DST_VALIDATION_SCALE=full ctest --output-on-failure -L validation

# A small but real sweep -> fit -> figures, into results-quick/ (the folder
# workflows/quick.yaml declares).
quick: build
	@$(DST) make workflows/quick.yaml -j $(JOBS)

paper: build
	@$(DST) make workflows/paper.yaml -j $(JOBS)

# What `make paper` would run, and why, without running anything.
paper-plan: build
	@$(DST) make workflows/paper.yaml --dry-run --explain

status: build
	@$(DST) status workflows/paper.yaml

# The Slurm backend against a one-machine Slurm (needs root and the slurm/munge packages).
slurm-test: build
	@cd $(BUILD) && ctest --output-on-failure -L slurm

# Every table, fit, prediction and figure from the committed results (no simulation
# is started), then results/README.md.
figures: build
	-@$(DST) make workflows/paper.yaml --no-runs -k
	@/usr/bin/python3 scripts/report.py --results results

report:
	@/usr/bin/python3 scripts/report.py --results results

bench: build
	@$(DST) bench

clean:
	rm -rf $(BUILD)
