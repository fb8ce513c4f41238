# Polibot onboard stack. `make demo` and `make test` do everything on a fresh Debian 12 machine.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
PREFIX ?= /usr/local
.PHONY: all deps build test demo bench test-asan fuzz format lint clean install package

all: build

deps:
	bash tools/install_deps.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(CMAKE_FLAGS)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j 2 --timeout 900

# Install into PREFIX (PREFIX=/usr puts params in /etc/polibot, as the Debian package does).
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# The Debian package: $(BUILD)/package/polibot_<version>_amd64.deb
package: build
	cd $(BUILD) && cpack -G DEB -B $(abspath $(BUILD))/package
	@ls -l $(BUILD)/package/*.deb

# make demo [SCENARIO=name] [FEEDBACK=on|off]: e.g. SCENARIO=mars_hidden_sand (issue 19)
demo: build
	SCENARIO="$(SCENARIO)" FEEDBACK="$(FEEDBACK)" bash tools/demo/run_demo.sh $(BUILD)

bench: build
	bash tools/run_benchmarks.sh $(BUILD)

test-asan: deps
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DPOLIBOT_SANITIZE=ON
	cmake --build build-asan -j $(JOBS)
	cd build-asan && ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j 2 --timeout 1800 -LE no_asan

# libFuzzer targets (tests/fuzz) in build-fuzz with clang: FUZZ_SECONDS per target (default 600).
FUZZ_SECONDS ?= 600
fuzz: deps
	bash tools/fuzz/run_fuzz.sh long $(FUZZ_SECONDS)

# Function length / cyclomatic complexity limits (issue 17): lizard -C 30 -L 100 -w onboard firmware
# sim, failing on any warning. Checks only; it never reformats (that is `make format`).
lint:
	bash tests/lint/test_lint.sh

format:
	find firmware onboard sim tools tests -name '*.cpp' -o -name '*.hpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD) build-asan build-fuzz
