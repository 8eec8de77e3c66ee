#include "blendtile/stochastic.h"

#include <algorithm>
#include <cmath>

namespace blendtile {

namespace {

// The blend of one run. Sharpness 1 (the default) skips pow(); weights computed in float from the
// run's integers, so every pixel's weights depend on its own coordinates only.
template <bool kSharpened>
void blend_run(const GaussianTiles& tiles, const TriangleRun& run, const int64_t map_x0, int64_t y,
               uint64_t seed, float sharpness, float* out) {
  const int tw = tiles.width(), th = tiles.height();
  const float* rows[3];
  int tx[3];
  for (int k = 0; k < 3; ++k) {
    const StochasticVertex v =
        stochastic_vertex(seed, run.vertex_c[k], run.vertex_r[k], tw, th, tiles.count());
    rows[k] = tiles.gaussian(v.variant).row(periodic_index(y + v.offset_y, th));
    tx[k] = periodic_index(map_x0 + run.map_x + v.offset_x, tw);
  }
  const float inv_period = 1.0f / static_cast<float>(run.period);
  const float v = static_cast<float>(run.b) / static_cast<float>(run.a_step / 2);
  float* o = out + run.map_x;
  int64_t a = run.a0;
  for (int i = 0; i < run.length; ++i, a += run.a_step) {
    const float u = static_cast<float>(a) * inv_period;
    float w0, w1, w2;
    if (run.upper) {
      w0 = u + v - 1.0f, w1 = 1.0f - u, w2 = 1.0f - v;
    } else {
      w0 = 1.0f - u - v, w1 = u, w2 = v;
    }
    w0 = std::max(w0, 0.0f);
    if constexpr (kSharpened) {
      w0 = std::pow(w0, sharpness), w1 = std::pow(w1, sharpness), w2 = std::pow(w2, sharpness);
    }
    const float sum = w0 * rows[0][tx[0]] + w1 * rows[1][tx[1]] + w2 * rows[2][tx[2]];
    const float norm = std::sqrt(w0 * w0 + w1 * w1 + w2 * w2);
    o[i] = tiles.to_tile(sum / norm);
    for (int k = 0; k < 3; ++k) {
      if (++tx[k] == tw) tx[k] = 0;
    }
  }
}

}  // namespace

void render_stochastic_row(const GaussianTiles& tiles, const MapOptions& o, int row, float* out) {
  const TriangleGrid grid = triangle_grid(effective_patch(o, tiles.width(), tiles.height()));
  const int64_t y = o.y + row;
  const bool sharpened = o.sharpness != 1.0f;
  for_each_triangle_run(o, grid, row, [&](const TriangleRun& run) {
    if (sharpened) {
      blend_run<true>(tiles, run, o.x, y, o.seed, o.sharpness, out);
    } else {
      blend_run<false>(tiles, run, o.x, y, o.seed, o.sharpness, out);
    }
  });
}

}  // namespace blendtile
