#!/usr/bin/env bash
# Issue targets 4 and 6 from the Google Benchmark programs (medians of REPS repetitions): Perlin
# fBm beside libnoise's Perlin module, the map encoder's cost per pixel from 1024² to 16384², the
# pipeline's time per N² log N from 256² to 2048², the hinted deflater against libdeflate level 1
# on the same map rows, and a cold map request against a cached one.
#   bench/core_ratios.sh [REPS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
source "$root/bench/bench_lib.sh"
bench_ready
reps=${1:-5}
build=${BUILD_DIR:-$root/build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true
  --benchmark_format=json)
"$build/bench/blendtile_bench" "${flags[@]}" >"$work/core.json"
"$build/bench/blendtile_server_bench" "${flags[@]}" --benchmark_filter='NewTile|Cached' \
  >"$work/server.json"
python3 - "$work/core.json" "$work/server.json" <<'PY'
import json, math, sys
med = {}
for path in sys.argv[1:]:
    for b in json.load(open(path))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            med[b["run_name"]] = b
def t(name): return med[name]["real_time"] * {"ms": 1e-3, "us": 1e-6, "ns": 1e-9}[med[name]["time_unit"]]
def rate(name): return med[name]["items_per_second"]
p = rate("BM_PerlinFbm/1024") / 1e6
line = f"4. Perlin fBm 1024x1024, 5 octaves, one thread: {p:.0f} Mpix/s (target >= 100)"
if "BM_LibnoisePerlin/1024" in med:
    n = rate("BM_LibnoisePerlin/1024") / 1e6
    line += f"; libnoise Perlin {n:.1f} Mpix/s; ratio {p/n:.0f}x"
print(line)
per_px = {s: t(f"BM_MapEncode/{s}/real_time") / (s * s) for s in (1024, 4096, 16384)}
print("6a. map encode, ns per pixel: " + ", ".join(f"{s}²: {v*1e9:.2f}" for s, v in per_px.items())
      + f"; ratio 16384²/1024² = {per_px[16384]/per_px[1024]:.2f} (target <= 1.2)")
plain = t("BM_MapEncodePlain/4096/real_time")
print(f"    4096² in process: fast path {t('BM_MapEncode/4096/real_time')*1e3:.1f} ms, "
      f"plain path {plain*1e3:.0f} ms")
norm = {n: t(f"BM_TilePipeline/{n}/real_time") / (n * n * math.log2(n)) for n in (256, 512, 1024, 2048)}
print("6b. tile pipeline, ns per N² log2 N: " + ", ".join(f"{n}²: {v*1e9:.2f}" for n, v in norm.items())
      + f"; ratio 2048²/256² = {norm[2048]/norm[256]:.2f} (target: no growth, <= 1)")
for size, tile in ((4096, 128), (512, 256)):
    h, l = f"BM_DeflateMapRowsHinted/{size}/{tile}/real_time", f"BM_DeflateMapRowsLibdeflate1/{size}/{tile}/real_time"
    print(f"6d. deflate of a {size}² map's rows ({tile}² tile): hinted {t(h)*1e3:.2f} ms, "
          f"libdeflate level 1 {t(l)*1e3:.2f} ms; time ratio {t(h)/t(l):.2f}, size ratio "
          f"{med[h]['compressed_bytes']/med[l]['compressed_bytes']:.2f}")
cold, cached = t("BM_MapRequestNewTile/iterations:200/real_time"), t("BM_MapRequestCached/real_time")
print(f"6c. 512² map over one kept-alive connection: cold (a new tile's first map) {cold*1e3:.2f} ms, cached {cached*1e6:.0f} us; "
      f"ratio {cold/cached:.1f} (target <= 5)")
PY
