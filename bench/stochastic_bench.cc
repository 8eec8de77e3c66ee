// The stochastic kernel (core/src/stochastic.cc) alone, on one thread: render_stochastic_row over
// every row of a map, into floats, and into 8-bit samples as the PNG encoder stores them
// (store_png_samples). items/s is pixels/s; the target is 100 Mpix/s on 8-bit output, and
// the same at every map size (cost linear in pixels). Args: tile side, map side.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "blendtile/gaussian.h"
#include "blendtile/parallel.h"
#include "blendtile/stochastic.h"
#include "blendtile/tile.h"
#include "png_codec.h"

namespace blendtile {
namespace {

GaussianTiles perlin_gaussian(int size) {
  TileRecipe r;
  r.width = r.height = size;
  return GaussianTiles(make_tiles(r, nullptr)->variants);
}

MapOptions stochastic_map(int size) {
  MapOptions m;
  m.width = m.height = size;
  m.x = -1000003, m.y = 77777;  // away from the origin, where nothing lines up with the grid
  m.arrangement = Arrangement::kStochastic;
  return m;
}

void BM_StochasticRows(benchmark::State& state) {
  set_thread_count(1);
  const GaussianTiles tiles = perlin_gaussian(static_cast<int>(state.range(0)));
  const MapOptions m = stochastic_map(static_cast<int>(state.range(1)));
  std::vector<float> row(m.width);
  for (auto _ : state) {
    for (int y = 0; y < m.height; ++y) render_stochastic_row(tiles, m, y, row.data());
    benchmark::DoNotOptimize(row.data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t{m.width} * m.height);
  set_thread_count(0);
}
BENCHMARK(BM_StochasticRows)
    ->Args({128, 128})
    ->Args({128, 1024})
    ->Args({1024, 1024})
    ->Unit(benchmark::kMillisecond);

void BM_StochasticRows8(benchmark::State& state) {
  set_thread_count(1);
  const GaussianTiles tiles = perlin_gaussian(static_cast<int>(state.range(0)));
  const MapOptions m = stochastic_map(static_cast<int>(state.range(1)));
  std::vector<float> row(m.width);
  std::vector<uint8_t> bytes(m.width);
  for (auto _ : state) {
    for (int y = 0; y < m.height; ++y) {
      render_stochastic_row(tiles, m, y, row.data());
      store_png_samples(row.data(), row.size(), 8, bytes.data());
    }
    benchmark::DoNotOptimize(bytes.data());
  }
  state.SetItemsProcessed(state.iterations() * int64_t{m.width} * m.height);
  set_thread_count(0);
}
BENCHMARK(BM_StochasticRows8)
    ->Args({128, 128})
    ->Args({128, 1024})
    ->Args({1024, 1024})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace blendtile
