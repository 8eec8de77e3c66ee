// The stochastic arrangement (docs/design.md §2.8): the plane cut into a grid of near-equilateral
// triangles, each vertex showing the tile (a variant, with variants) at its own hashed integer
// offset, the three of a pixel's triangle blended in Gaussian space with the variance-preserving
// operator Σ wᵢGᵢ / √(Σ wᵢ²) and mapped back through the tile's quantiles (Heitz & Neyret, HPG
// 2018; Deliot & Heitz, GPU Zen 2, 2019). The grid is integer: a pixel's triangle and weights
// depend only on its coordinates modulo the grid, so they are the same at ±2^40 as at the origin.
// Rules: the layout (triangle_grid, for_each_triangle_run, stochastic_vertex) is part of the
// output format; render_stochastic_row takes options that passed validate(). Pure; thread-safe.
#pragma once

#include <cmath>
#include <cstdint>

#include "blendtile/gaussian.h"
#include "blendtile/hash.h"
#include "blendtile/map.h"
#include "blendtile/periodic.h"

namespace blendtile {

// Vertex (c, r) of the grid sits at plane point (c·patch + r·patch/2, r·row_height): rows of
// vertices `patch` apart, each row shifted by half a side, row_height = round(patch·√3/2).
struct TriangleGrid {
  int patch = 0;
  int row_height = 0;
};

inline TriangleGrid triangle_grid(int patch) {
  const int row_height = static_cast<int>(std::lround(patch * 0.8660254037844386));
  return {patch, row_height < 1 ? 1 : row_height};
}

// What a vertex shows: the tile of `variant` at offset (offset_x, offset_y), so that plane pixel
// (x, y) reads tile sample ((x + offset_x) mod W, (y + offset_y) mod H).
struct StochasticVertex {
  int variant = 0;
  int offset_x = 0;
  int offset_y = 0;
};

inline StochasticVertex stochastic_vertex(uint64_t seed, int64_t c, int64_t r, int tile_width,
                                          int tile_height, int variants) {
  const uint64_t h = hash_values(
      {0x73746f63ULL /* "stoc" */, seed, static_cast<uint64_t>(c), static_cast<uint64_t>(r)});
  StochasticVertex v;
  v.offset_x = static_cast<int>((h & 0xffffffffULL) % static_cast<uint64_t>(tile_width));
  v.offset_y = static_cast<int>((h >> 32) % static_cast<uint64_t>(tile_height));
  v.variant = variants > 1 ? static_cast<int>(mix64(h) % static_cast<uint64_t>(variants)) : 0;
  return v;
}

// A run of map pixels [map_x, map_x + length) of one row inside one triangle. With
// a = a0 + i·a_step for the run's pixel i, u = a / period and v = b / row_height (both in [0, 1)),
// the weights of vertex[0], vertex[1], vertex[2] are (1 − u − v, u, v) in a lower triangle and
// (u + v − 1, 1 − u, 1 − v) in an upper one.
struct TriangleRun {
  int map_x = 0;
  int length = 0;
  bool upper = false;
  int64_t vertex_c[3] = {0, 0, 0};
  int64_t vertex_r[3] = {0, 0, 0};
  int64_t a0 = 0;
  int64_t a_step = 0;
  int64_t period = 0;  // 2 · row_height · patch
  int64_t b = 0;
};

// Calls f(const TriangleRun&) for each run of row `row` of the map, left to right. In skewed grid
// coordinates a = 2·row_height·x − patch·y counts 1/period of a cell along x: a cell is one
// period of a, and its lower triangle the part where (a mod period) + 2·patch·b < period.
template <typename F>
void for_each_triangle_run(const MapOptions& o, const TriangleGrid& g, int row, F&& f) {
  const int64_t y = o.y + row;
  const int64_t r = period_of(y, g.row_height);
  TriangleRun run;
  run.b = y - r * g.row_height;
  run.a_step = 2 * int64_t{g.row_height};
  run.period = run.a_step * g.patch;
  const int64_t split = 2 * int64_t{g.patch} * (g.row_height - run.b);
  const int64_t a_start = run.a_step * o.x - int64_t{g.patch} * y;
  int64_t c = a_start >= 0 ? a_start / run.period : -((-a_start + run.period - 1) / run.period);
  int64_t a = a_start - c * run.period;
  for (int x = 0; x < o.width;) {
    run.upper = a >= split;
    const int64_t end = run.upper ? run.period : split;
    const int64_t steps = (end - a + run.a_step - 1) / run.a_step;
    run.map_x = x;
    run.length = static_cast<int>(steps < o.width - x ? steps : o.width - x);
    run.a0 = a;
    if (run.upper) {
      run.vertex_c[0] = c + 1, run.vertex_r[0] = r + 1;
      run.vertex_c[1] = c, run.vertex_r[1] = r + 1;
      run.vertex_c[2] = c + 1, run.vertex_r[2] = r;
    } else {
      run.vertex_c[0] = c, run.vertex_r[0] = r;
      run.vertex_c[1] = c + 1, run.vertex_r[1] = r;
      run.vertex_c[2] = c, run.vertex_r[2] = r + 1;
    }
    f(static_cast<const TriangleRun&>(run));
    x += run.length;
    a += run.length * run.a_step;
    if (a >= run.period) a -= run.period, ++c;
  }
}

// Row `row` of a stochastic map of the Gaussianized variants: options.width samples.
void render_stochastic_row(const GaussianTiles& tiles, const MapOptions& options, int row,
                           float* out);

// The same row computed plainly, one pixel at a time as the comments above define it: the
// reference that render_stochastic_row (each vertex hashed once per row, runs cut where a tile
// row wraps, four pixels at a time) is held to, float for float, by a test.
void render_stochastic_row_plain(const GaussianTiles& tiles, const MapOptions& options, int row,
                                 float* out);

}  // namespace blendtile
