# Thin wrapper: installs missing Debian packages, then configures, builds and runs.
#   make demo   the main job: a 60 degree slope failing under an earthquake, metrics and pictures in runs/demo
#   make test   the doctest suites through ctest (make test-fast: only those labelled fast)
#   make bench  throughput benchmark (seisph bench --quick)
#   make test-sanitize  the fast tests under AddressSanitizer + UBSan (build-asan, gcc)
#   make fuzz   libFuzzer targets for every reader of user files (build-fuzz, clang)
#   make format / make format-check   clang-format the C++ sources in place / list what differs
BUILD ?= build
JOBS ?= $(shell nproc)
PACKAGES = cmake make g++ pkg-config libeigen3-dev libboost-dev libboost-program-options-dev \
           libboost-filesystem-dev libtomlplusplus-dev doctest-dev libpng-dev zlib1g-dev \
           libcairo2-dev fonts-dejavu-core nlohmann-json3-dev slurm-wlm munge libopenmpi-dev openmpi-bin
# slurm-wlm and munge: the Slurm scheduler's test (tests/cli/test_slurm.cpp) starts its own
# slurmctld, slurmd and munged on localhost. Open MPI: the MPI layer (SEISPH_MPI, on when CMake
# finds it) and its mpirun tests (tests/mpi).

# The fuzz target only: clang with libFuzzer (in libclang-rt-14-dev) and its OpenMP runtime.
FUZZ_PACKAGES = clang clang-14 libclang-rt-14-dev libomp-14-dev

.PHONY: deps fuzz-deps format-deps configure build test test-fast demo bench test-sanitize fuzz format format-check clean readme-keys

deps:
	@missing=""; for p in $(PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update -q && $$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing; \
	fi

fuzz-deps:
	@$(MAKE) --no-print-directory deps PACKAGES="$(FUZZ_PACKAGES)"

format-deps:
	@$(MAKE) --no-print-directory deps PACKAGES="clang-format"

# .clang-format at the top; every tracked C++ file (git ls-files), nothing generated.
FORMAT_FILES = $(shell git ls-files '*.cpp' '*.hpp' '*.h')

format: format-deps
	clang-format -i $(FORMAT_FILES)

format-check: format-deps
	clang-format --dry-run -Werror $(FORMAT_FILES)

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# The suites that simulate little (ctest label "fast"): the loop while working.
test-fast: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) -L fast

# README's key reference (between its "seisph describe --markdown" markers), regenerated from
# the core schema (core/src/schema.cpp); unit_tests checks that the two agree.
readme-keys: build
	$(BUILD)/bin/seisph describe --markdown > $(BUILD)/keys.md
	awk -v f=$(BUILD)/keys.md '/<!-- seisph describe --markdown: begin -->/ { print; print ""; \
	  while ((getline l < f) > 0) print l; print ""; skip = 1; next } \
	  /<!-- seisph describe --markdown: end -->/ { skip = 0 } !skip' README.md > README.md.new
	mv README.md.new README.md

demo: build
	$(BUILD)/bin/seisph run configs/demo/slope_shaken.toml --out runs/demo --force

bench: build
	$(BUILD)/bin/seisph bench --quick --out runs/bench

# Sanitizers: RelWithDebInfo (optimised, so the simulating tests stay fast, with line numbers in
# reports), every target built with ASan + UBSan, the plugins (dlopen'ed MODULE libraries) too.
# gcc links the shared ASan runtime into the executables first, so a plugin dlopen'ed later
# (itself linked against libasan) shares the executable's allocator and shadow memory; an
# uninstrumented plugin (the SDK test's) loads into it as well. ASAN_OPTIONS:
#   detect_leaks=1            leaks are findings (LeakSanitizer; on by default, stated here)
#   fast_unwind_on_malloc=0   unwind allocation stacks with the slow unwinder, so that frames in
#                             libstdc++, Boost.DLL and the plugins (no frame pointers assumed)
#                             are complete in leak and use-after-free reports
#   strict_string_checks=1    check the whole C string given to strtod and friends (the readers)
#   exitcode=23               a finding exits 23, never one of the CLI's own codes 0-3, so the
#                             catalogue's exit-code check cannot mistake one for the other
# The registry unloads plugins (dlclose) when it is destroyed, after their objects: a leak of a
# plugin's would then show as "<unknown module>" frames; none is reported at present. No
# suppressions and no ODR relaxation are needed. UBSan: every finding is fatal
# (-fno-sanitize-recover) and printed with a stack. The slow verification suites are left out.
ASAN_BUILD ?= build-asan
SANITIZE_FLAGS = -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
SANITIZE_ENV = ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0:strict_string_checks=1:exitcode=23 \
               UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

test-sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
	  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
	  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined"
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	cd $(ASAN_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j$(JOBS) -E '^verification_tests'

# libFuzzer: clang builds the core, the CLI and the plugins (the case fuzzer loads them) with
# coverage, ASan and UBSan, plus one executable per target (tests/fuzz/CMakeLists.txt), in build-fuzz.
# Each target runs FUZZ_SECONDS on its corpus: the hand-written seeds in tests/fuzz/corpus/<target>,
# the repository's cases and records (build-fuzz/fuzz-seeds/<target>, copied at configure), and
# what earlier runs found (build-fuzz/fuzz-corpus/<target>, the one written to). Crashing inputs
# land in build-fuzz/fuzz-findings/<target>/; the loop stops at the first target that crashes.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS = fuzz_parse_case fuzz_read_at2 fuzz_read_knet fuzz_read_csv fuzz_read_json fuzz_load_state fuzz_read_run_csv fuzz_load_study

fuzz: fuzz-deps deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DSEISPH_BUILD_FUZZ=ON -DSEISPH_BUILD_TESTS=OFF
	cmake --build $(FUZZ_BUILD) -j$(JOBS)
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p $(FUZZ_BUILD)/fuzz-corpus/$$t $(FUZZ_BUILD)/fuzz-findings/$$t; \
	  dict=""; [ -f tests/fuzz/$$t.dict ] && dict="-dict=tests/fuzz/$$t.dict"; \
	  echo "== $$t: $(FUZZ_SECONDS) s"; \
	  ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 UBSAN_OPTIONS=print_stacktrace=1 OMP_NUM_THREADS=1 \
	    $(FUZZ_BUILD)/bin/$$t -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	    $$dict -artifact_prefix=$(FUZZ_BUILD)/fuzz-findings/$$t/ \
	    $(FUZZ_BUILD)/fuzz-corpus/$$t tests/fuzz/corpus/$$t $(FUZZ_BUILD)/fuzz-seeds/$$t; \
	done

clean:
	rm -rf $(BUILD)
