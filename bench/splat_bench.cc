// A 4096² 4-layer splat and 4-layer blend beside the 2-layer blend: the rows alone (weights,
// quantization, layer sampling), no encoding. A 256² tile of 4 variants; 512² RGB textures.
#include <benchmark/benchmark.h>

#include <vector>

#include "blendtile/blend.h"
#include "blendtile/splat.h"
#include "blendtile/tile.h"

namespace blendtile {
namespace {

constexpr int kSide = 4096;

const TileSet& tiles() {
  static const TileSet set = [] {
    TileRecipe r;
    r.width = r.height = 256;
    r.variants = 4;
    r.border = 32;
    return *make_tiles(r, nullptr);
  }();
  return set;
}

Image texture(uint32_t seed) {
  Image img(512, 512, 3);
  uint32_t s = seed;
  for (int i = 0; i < 512 * 512 * 3; ++i) {
    s = s * 1664525u + 1013904223u;
    img.data()[i] = static_cast<float>(s >> 8) / 16777216.0f;
  }
  return img;
}

const MapOptions kMap{kSide, kSide, 0, 0, 1};

void BM_Blend2(benchmark::State& state) {
  const Image a = texture(1), b = texture(2);
  std::vector<float> row(kSide * 3);
  for (auto _ : state) {
    BlendRows rows(tiles().variants, kMap, a, b, {0.5, 0.2});
    for (int y = 0; y < kSide; ++y) rows.row(y, row.data());
    benchmark::DoNotOptimize(row.data());
  }
  state.SetItemsProcessed(state.iterations() * kSide * kSide);
}
BENCHMARK(BM_Blend2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Blend4(benchmark::State& state) {
  const Image t[] = {texture(1), texture(2), texture(3), texture(4)};
  const BlendLayer layers[] = {{&t[0], {}}, {&t[1], {}}, {&t[2], {}}, {&t[3], {}}};
  LayerOptions o;
  o.layers = 4;
  if (!resolve(o).ok()) state.SkipWithError("options");
  std::vector<float> row(kSide * 3);
  for (auto _ : state) {
    WeightRows weights({tiles().variants, nullptr}, kMap, o);
    LayerBlendRows rows(weights, layers);
    for (int y = 0; y < kSide; ++y) rows.row(y, row.data());
    benchmark::DoNotOptimize(row.data());
  }
  state.SetItemsProcessed(state.iterations() * kSide * kSide);
}
BENCHMARK(BM_Blend4)->Unit(benchmark::kMillisecond)->UseRealTime();

// state.range(0): the scale (255 for 8-bit outputs, 0 for float ones).
void BM_Splat4(benchmark::State& state) {
  LayerOptions o;
  o.layers = 4;
  if (!resolve(o).ok()) state.SkipWithError("options");
  std::vector<float> row(kSide * 4);
  for (auto _ : state) {
    WeightRows weights({tiles().variants, nullptr}, kMap, o);
    SplatRows rows(weights, {1, 0}, static_cast<uint32_t>(state.range(0)));
    for (int y = 0; y < kSide; ++y) rows.row(y, row.data());
    benchmark::DoNotOptimize(row.data());
  }
  state.SetItemsProcessed(state.iterations() * kSide * kSide);
}
BENCHMARK(BM_Splat4)->Arg(255)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace blendtile
