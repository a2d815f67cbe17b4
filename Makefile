# Convenience front end. Every target installs missing Debian packages and builds first.
BUILD ?= build
JOBS ?= $(shell nproc)
DST = $(BUILD)/dst

.PHONY: deps build test test-all quick paper figures bench clean

deps:
	@scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

# The default test suite (unit + validation at reduced size + integration).
test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# A small but real sweep -> fit -> figures, into results-quick/.
quick: build
	@$(DST) make workflows/quick.yaml -j $(JOBS) --results results-quick

paper: build
	@$(DST) make workflows/paper.yaml -j $(JOBS)

figures: build
	@$(DST) make workflows/paper.yaml figures

bench: build
	@$(DST) bench

clean:
	rm -rf $(BUILD)
