# Shell helpers for bench/*.sh. Source it after setting `root` (the repository); needs bash.

# bench_ready: what the benchmarks compare against, from Debian's packages (quick when present),
# and the Release build; skipped when bench/run.sh has done both (BLENDTILE_BENCH_READY).
bench_ready() {
  [[ -n "${BLENDTILE_BENCH_READY:-}" ]] && return 0
  "$root/scripts/install-deps.sh" --bench >/dev/null
  "$root/scripts/build.sh" "$root/build" >/dev/null
}
