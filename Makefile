# The two commands of the README: `make demo` and `make test`.
# Each installs the Debian packages it needs (as root, via apt) and builds.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
DEBIAN_PACKAGES := cmake g++ make libeigen3-dev nlohmann-json3-dev libcli11-dev \
  libcpp-httplib-dev libgtest-dev libgmock-dev libbenchmark-dev libdsdp-dev libssl-dev \
  libblas3 liblapack3 python3 python3-numpy python3-cvxopt chromium clang-format git \
  python3-dev python3-pytest pybind11-dev libboost-math-dev
# Node.js and npm (for the report's chart library and the browser tests): Debian's
# packages only where the machine has no node/npm of its own (a preinstalled Node
# conflicts with Debian's npm package).
NODE_PACKAGES := $(if $(shell command -v node),,nodejs) $(if $(shell command -v npm),,npm)
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build test demo bench clean format sanitize fuzz

all: build

deps:
	@missing=$$(for p in $(DEBIAN_PACKAGES) $(NODE_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "Installing Debian packages:" $$missing; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

build: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

demo: build
	$(BUILD_DIR)/bin/lyapcert demo --out demo

bench: build
	bench/run_all.sh $(BUILD_DIR)

# ASan + UBSan build of the library, the CLI and the tests (docs/performance.md,
# "Sanitizers"), then the unit and CLI tests. The install tests are left out:
# their consumer project is a separate CMake build that links the installed
# (instrumented) library without the sanitizer runtime. Warnings are not
# errors here nor in `fuzz` (LYAPCERT_WERROR=OFF): -Werror gates the release
# build `make test` runs; instrumented or clang builds only report.
SANITIZE_DIR ?= build-sanitize
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
# The chart library of an existing build is reused (no second npm ci).
WEB_MODULES = $(if $(wildcard $(BUILD_DIR)/web/node_modules/echarts),-DLYAPCERT_WEB_MODULES=$(abspath $(BUILD_DIR)/web/node_modules))
sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)" \
	  -DLYAPCERT_SANITIZE=ON -DLYAPCERT_WERROR=OFF -DLYAPCERT_BUILD_BENCHMARKS=OFF \
	  -DLYAPCERT_BUILD_EXAMPLES=OFF $(WEB_MODULES)
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
	UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j $(JOBS) -E '^install\.'

# libFuzzer targets (docs/fuzzing.md): Debian's clang and libclang-rt-14-dev,
# the library instrumented (ASan + UBSan + coverage) in build-fuzz, then each
# target for FUZZ_SECONDS on its corpus (new inputs kept in build-fuzz/fuzz,
# crashes in build-fuzz/fuzz/artifacts).
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := csv certificate row_parser ulog
fuzz: deps
	@missing=$$(for p in clang libclang-rt-14-dev; do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "Installing Debian packages:" $$missing; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi
	cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SANITIZE_FLAGS)" \
	  -DLYAPCERT_FUZZ=ON -DLYAPCERT_WERROR=OFF -DLYAPCERT_BUILD_BENCHMARKS=OFF \
	  -DLYAPCERT_BUILD_EXAMPLES=OFF $(WEB_MODULES)
	cmake --build $(FUZZ_DIR) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))
	@for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_DIR)/fuzz/corpus/$$t $(FUZZ_DIR)/fuzz/artifacts/$$t; \
	  echo "fuzz_$$t: $(FUZZ_SECONDS) s"; \
	  $(FUZZ_DIR)/bin/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=2048 -timeout=10 \
	    -print_final_stats=1 -artifact_prefix=$(FUZZ_DIR)/fuzz/artifacts/$$t/ \
	    $(FUZZ_DIR)/fuzz/corpus/$$t tests/fuzz/corpus/$$t || exit 1; \
	done

format:
	clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	rm -rf $(BUILD_DIR)
