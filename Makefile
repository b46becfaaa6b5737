# vmrheo: the two commands of a fresh machine are `make demo` and `make test`.
# Each installs what is missing (scripts/install-deps.sh), configures and builds.
BUILD ?= build
JOBS ?= 2
DEMO_OUT ?= demo_out
WERROR ?= $(if $(CI),ON,OFF)
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test test-sanitize fuzz bench install clean python

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DVMR_WERROR=$(WERROR) $(CMAKE_FLAGS)

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DVMR_WERROR=$(WERROR) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/vmrheo demo --force --out $(DEMO_OUT)
	@echo "demo: outputs are in $(DEMO_OUT)/run (timeseries.csv, run.json, final.state) and $(DEMO_OUT)/flowcurve (flowcurve.csv and its plots)"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer.
test-sanitize: deps
	cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVMR_SANITIZE=ON -DVMR_WERROR=$(WERROR)
	cmake --build $(BUILD)-asan -j $(JOBS)
	cd $(BUILD)-asan && ctest --output-on-failure -j $(JOBS)

# Each libFuzzer target (tests/fuzz) for FUZZ_TIME seconds from the committed
# corpus; needs clang (scripts/install-deps.sh --fuzz). New inputs go to
# $(BUILD)-fuzz/fuzz-work/TARGET, crashes to $(BUILD)-fuzz/crash-TARGET-*: the
# committed corpus is only read. One target at a time (each uses one core).
FUZZ_TIME ?= 60
FUZZ_FLAGS ?= -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1
FUZZ_MAXLEN_state = 16384
FUZZ_MAXLEN_config = 8192
FUZZ_MAXLEN_csv = 16384
fuzz:
	@bash scripts/install-deps.sh --fuzz
	CC=clang cmake -S . -B $(BUILD)-fuzz -DVMR_FUZZ=ON -DVMR_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
	cmake --build $(BUILD)-fuzz -j $(JOBS) --target fuzz_state fuzz_config fuzz_csv
	@set -e; for t in state config csv; do \
	  case $$t in state) ml=$(FUZZ_MAXLEN_state);; config) ml=$(FUZZ_MAXLEN_config);; csv) ml=$(FUZZ_MAXLEN_csv);; esac; \
	  mkdir -p $(BUILD)-fuzz/fuzz-work/$$t; \
	  echo "== fuzz_$$t for $(FUZZ_TIME) s"; \
	  $(BUILD)-fuzz/tests/fuzz/fuzz_$$t -dict=tests/fuzz/$$t.dict -max_len=$$ml -max_total_time=$(FUZZ_TIME) \
	    $(FUZZ_FLAGS) -artifact_prefix=$(BUILD)-fuzz/crash-$$t- \
	    $(BUILD)-fuzz/fuzz-work/$$t tests/fuzz/corpus/$$t; \
	done

# The Python extension vmrheo._core and its package in $(BUILD)/python
# (PYTHONPATH=$(BUILD)/python; docs/python.md).
python: configure
	cmake --build $(BUILD) -j $(JOBS) --target python

bench: build
	$(BUILD)/vmr_bench

install: build
	cmake --install $(BUILD)

clean:
	rm -rf $(BUILD)
