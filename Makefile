# vmrheo: the two commands of a fresh machine are `make demo` and `make test`.
# Each installs what is missing (scripts/install-deps.sh), configures and builds.
BUILD ?= build
JOBS ?= 2
DEMO_OUT ?= demo_out
WERROR ?= $(if $(CI),ON,OFF)
CMAKE_FLAGS ?=

.PHONY: all deps configure build demo test test-sanitize bench install clean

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
	$(BUILD)/vmrheo demo --out $(DEMO_OUT)
	@echo "demo: outputs are in $(DEMO_OUT)/ (timeseries.csv, run.json, final.state, ...)"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer.
test-sanitize: deps
	cmake -S . -B $(BUILD)-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVMR_SANITIZE=ON -DVMR_WERROR=$(WERROR)
	cmake --build $(BUILD)-asan -j $(JOBS)
	cd $(BUILD)-asan && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/vmr_bench

install: build
	cmake --install $(BUILD)

clean:
	rm -rf $(BUILD)
