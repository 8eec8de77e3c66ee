#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) in build-fuzz and runs each for SECONDS,
# growing a working corpus in build-fuzz/corpus/ from the seeds in fuzz/corpus/. Prints each
# target's executions and coverage; exits non-zero on the first crash, leak or failed check
# (the input is left as build-fuzz/crash-*; add it to fuzz/corpus/ with the fix).
#   scripts/fuzz.sh [SECONDS] [TARGET…]    default 60 s each, all of recipe query shade decode hinted_deflate
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
seconds=${1:-60}
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(recipe query shade decode hinted_deflate)

scripts/install-deps.sh --fuzz >/dev/null
CC=clang CXX=clang++ scripts/build.sh build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBLENDTILE_BUILD_FUZZ=ON -DBLENDTILE_SANITIZE=address -DBLENDTILE_BUILD_TESTS=OFF \
  -DBLENDTILE_BUILD_BENCH=OFF >/dev/null

# A small quarantine: decodes free large buffers, and the default kept 2 GB of them.
# intercept_tls_get_addr=0: see scripts/test.sh (a LeakSanitizer tracer crash, not a finding).
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:quarantine_size_mb=64:intercept_tls_get_addr=0
export LSAN_OPTIONS=suppressions="$root/fuzz/lsan.supp"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for t in "${targets[@]}"; do
  work="build-fuzz/corpus/$t"
  mkdir -p "$work"
  echo "== ${t}_fuzzer for ${seconds} s"
  log="build-fuzz/${t}_fuzzer.log"
  # A single allocation over 256 MiB is a finding too: at the targets' 1 MP limit nothing needs it.
  (cd build-fuzz && "fuzz/${t}_fuzzer" -max_total_time="$seconds" -print_final_stats=1 \
    -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256 -max_len=65536 "corpus/$t" "$root/fuzz/corpus/$t") >"$log" 2>&1 ||
    { tail -n 60 "$log"; exit 1; }
  # The last status line gives coverage (cov: edges, ft: features); the stats give executions.
  grep -E '^#[0-9]+.*(DONE|pulse|REDUCE|NEW)' "$log" | tail -n 1
  grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$log"
done
