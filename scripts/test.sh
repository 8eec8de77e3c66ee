#!/usr/bin/env bash
# All the tests: installs what is missing, checks formatting, then builds and runs CTest in a
# Release tree, an ASan+UBSan tree and a TSan tree (the concurrency tests), and runs the fuzzers
# briefly (scripts/fuzz.sh for longer runs).
#   scripts/test.sh            everything
#   scripts/test.sh --quick    the Release tree only
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
scripts/install-deps.sh
scripts/fetch-test-images.sh build/testdata

echo "== clang-format"
git ls-files '*.cc' '*.h' | xargs clang-format --dry-run --Werror

# The docker label (scripts/docker-test.sh, a container engine and some 20 minutes) is left out:
# .ci/run runs that script once after this one.
run_ctest() {  # DIR [ctest args…]
  local dir=$1
  shift
  BLENDTILE_TESTDATA="$root/build/testdata" ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" \
    -LE docker "$@"
}

echo "== Release"
scripts/build.sh build
run_ctest build

if [[ "${1:-}" == "--quick" ]]; then exit 0; fi

echo "== ASan + UBSan"
scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBLENDTILE_SANITIZE=address \
  -DBLENDTILE_BUILD_BENCH=OFF
# intercept_tls_get_addr=0: the sanitizer runtimes of GCC 12 and clang 14 take a dynamic TLS block
# that happens to start 16 bytes into a page for glibc 2.19's layout, read a bogus range from it
# and crash LeakSanitizer's tracer at exit ("Tracer caught signal 11"), whatever the test did.
# Where blocks land depends on which libraries load first: it hit one test that loads
# OpenImageIO's module once libdeflate was linked in. Blocks of dlopen'ed libraries' thread-locals
# are then not scanned for pointers; none of ours live there.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:intercept_tls_get_addr=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions="$root/tests/lsan.supp" run_ctest build-asan

# Under TSan a SIGTERM now and then never reaches the handler (about 1 run in 30 here; the runtime
# defers signals), so the signal test runs in the two trees above only.
echo "== TSan (concurrency)"
scripts/build.sh build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBLENDTILE_SANITIZE=thread \
  -DBLENDTILE_BUILD_BENCH=OFF
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/tests/tsan.supp" \
  run_ctest build-tsan -R 'Determinism|Filters|Perlin|Map|PeriodicComponent|ParallelPool|Resample|PngRows|PngWriter|PngBands|CellsPng|ShadeEncode|PagePopulator|LruCache|GenerationGate|Store|TileService|Server|BadRequests|HostileClients|Security' -E 'SigtermExitsZero'

echo "== Fuzz (clang, ASan+UBSan): the seed corpora, then 20 s per target"
scripts/fuzz.sh 20
run_ctest build-fuzz
