// Functions of the map against the map alone, 4096² of a 256² tile with 4 variants, cells (arg 0)
// and stochastic (arg 1): the rows as an encoder takes them (ShadeRows beside MapRows, both over
// every core), and encoded as the server encodes them by default (8-bit PNG at zlib level 6; the
// shade has 3 channels to the map's 1).
// bench/shade_ratios.sh prints the ratios.
#include <benchmark/benchmark.h>

#include <memory>

#include "blendtile/gaussian.h"
#include "blendtile/map.h"
#include "blendtile/map_encode.h"
#include "blendtile/parallel.h"
#include "blendtile/shade.h"
#include "blendtile/shade_encode.h"
#include "blendtile/tile.h"

namespace blendtile {
namespace {

constexpr int kSide = 4096;

const std::vector<Plane>& bench_tiles() {
  static const std::vector<Plane> tiles = [] {
    TileRecipe r;
    r.variants = 4;
    return make_tiles(r, nullptr)->variants;
  }();
  return tiles;
}

MapOptions map_of(int64_t arrangement) {
  MapOptions o{kSide, kSide, 0, 0, 1};
  if (arrangement == 1) o.arrangement = Arrangement::kStochastic;
  return o;
}

// The stochastic map's Gaussianized tiles, made once (a server keeps them with its tiles).
std::shared_ptr<const GaussianTiles> gaussian_of(int64_t arrangement) {
  if (arrangement != 1) return nullptr;
  static const auto tiles = std::make_shared<const GaussianTiles>(bench_tiles());
  return tiles;
}

ShadeOptions shade_of(int64_t index) {
  ShadeOptions o;
  o.function = static_cast<ShadeFunction>(index);
  return o;
}

void set_label(benchmark::State& state, int64_t index) {
  state.SetLabel(shade_function_name(static_cast<ShadeFunction>(index)));
}

// The rows as an encoder takes them: bands of 16 rows over every core, each into a buffer of its
// own (no 4096² image in memory, whose page faults would be most of the time).
template <class Render>
void stream_rows(int channels, const Render& render) {
  parallel_for(kSide, 16, [&](int begin, int end) {
    std::vector<float> band(size_t{kSide} * channels * (end - begin));
    render(begin, end, band.data());
    benchmark::DoNotOptimize(band.data());
  });
}

void BM_MapRows(benchmark::State& state) {
  const MapRows rows(bench_tiles(), map_of(state.range(0)), gaussian_of(state.range(0)));
  for (auto _ : state) {
    stream_rows(1, [&](int begin, int end, float* out) {
      for (int y = begin; y < end; ++y) rows.row(y, out + size_t{kSide} * (y - begin));
    });
  }
  state.SetItemsProcessed(state.iterations() * int64_t{kSide} * kSide);
}
BENCHMARK(BM_MapRows)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Args: the function (0 ramp, 1 marble, 2 wood, 3 clouds, 4 normal), the arrangement.
void BM_ShadeRows(benchmark::State& state) {
  const ShadeRows rows(bench_tiles(), map_of(state.range(1)), shade_of(state.range(0)),
                       gaussian_of(state.range(1)));
  for (auto _ : state) {
    stream_rows(kShadeChannels,
                [&](int begin, int end, float* out) { rows.rows(begin, end, out); });
  }
  state.SetItemsProcessed(state.iterations() * int64_t{kSide} * kSide);
  set_label(state, state.range(0));
}
BENCHMARK(BM_ShadeRows)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_MapEncodePng(benchmark::State& state) {
  const auto gaussian = gaussian_of(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        encode_map(bench_tiles(), nullptr, map_of(state.range(0)), EncodeOptions{}, gaussian));
  }
  state.SetItemsProcessed(state.iterations() * int64_t{kSide} * kSide);
}
BENCHMARK(BM_MapEncodePng)->DenseRange(0, 1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ShadeEncodePng(benchmark::State& state) {
  const ShadeOptions o = shade_of(state.range(0));
  const auto gaussian = gaussian_of(state.range(1));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        encode_shade(bench_tiles(), map_of(state.range(1)), o, EncodeOptions{}, gaussian));
  }
  state.SetItemsProcessed(state.iterations() * int64_t{kSide} * kSide);
  set_label(state, state.range(0));
}
BENCHMARK(BM_ShadeEncodePng)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace blendtile
