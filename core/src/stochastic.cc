#include "blendtile/stochastic.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace blendtile {

namespace {

// The plain path. The blend of one run. Sharpness 1 (the default) skips pow(); weights computed in
// float from the run's integers, so every pixel's weights depend on its own coordinates only.
template <bool kSharpened>
void blend_run_plain(const GaussianTiles& tiles, const TriangleRun& run, const int64_t map_x0,
                     int64_t y, uint64_t seed, float sharpness, float* out) {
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

// The fast path: each vertex hashed once per row (its four neighbours in a small cache), each run
// cut into segments where no tile row wraps, and four pixels at a time with SSE2 in the same
// operations, in the same order, as blend_run_plain: the same floats (stochastic_test).

constexpr int kLastNode = GaussianTiles::kTableSize - 1;
constexpr float kNodesPerUnit = static_cast<float>(kLastNode / (2.0 * GaussianTiles::kTableRange));

// One pixel as blend_run_plain makes it, from its u, the run's v and the three samples.
template <bool kUpper, bool kSharpened>
inline float blend_pixel(const GaussianTiles& tiles, float u, float v, float g0, float g1, float g2,
                         float sharpness) {
  float w0, w1, w2;
  if constexpr (kUpper) {
    w0 = u + v - 1.0f, w1 = 1.0f - u, w2 = 1.0f - v;
  } else {
    w0 = 1.0f - u - v, w1 = u, w2 = v;
  }
  w0 = std::max(w0, 0.0f);
  if constexpr (kSharpened) {
    w0 = std::pow(w0, sharpness), w1 = std::pow(w1, sharpness), w2 = std::pow(w2, sharpness);
  }
  const float sum = w0 * g0 + w1 * g1 + w2 * g2;
  const float norm = std::sqrt(w0 * w0 + w1 * w1 + w2 * w2);
  return tiles.to_tile(sum / norm);
}

// The parameters a segment shares with its run.
struct SegmentParams {
  float inv_period = 0.0f;
  float v = 0.0f;
  int32_t a_step = 0;  // a < period < 2^31 (patch ≤ 16384): int32 converts to float as int64
  float sharpness = 1.0f;
};

// n pixels of one run whose samples are g[k][0 … n): no wrap inside; a = a0 + i·a_step.
template <bool kUpper, bool kSharpened>
void blend_segment(const GaussianTiles& tiles, const float* const g[3], int32_t a0,
                   const SegmentParams& p, int n, float* out) {
  int i = 0;
#if defined(__SSE2__)
  if constexpr (!kSharpened) {
    const float* table = tiles.table().data();
    const __m128 one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps(), v = _mm_set1_ps(p.v);
    const __m128 inv_period = _mm_set1_ps(p.inv_period);
    const __m128 range = _mm_set1_ps(static_cast<float>(GaussianTiles::kTableRange));
    const __m128 per_unit = _mm_set1_ps(kNodesPerUnit);
    const __m128 last = _mm_set1_ps(static_cast<float>(kLastNode));
    __m128i a = _mm_setr_epi32(a0, a0 + p.a_step, a0 + 2 * p.a_step, a0 + 3 * p.a_step);
    const __m128i a_step4 = _mm_set1_epi32(4 * p.a_step);
    for (; i + 4 <= n; i += 4, a = _mm_add_epi32(a, a_step4)) {
      const __m128 u = _mm_mul_ps(_mm_cvtepi32_ps(a), inv_period);
      __m128 w0, w1, w2;
      if constexpr (kUpper) {
        w0 = _mm_sub_ps(_mm_add_ps(u, v), one), w1 = _mm_sub_ps(one, u), w2 = _mm_sub_ps(one, v);
      } else {
        w0 = _mm_sub_ps(_mm_sub_ps(one, u), v), w1 = u, w2 = v;
      }
      // max(0, w) is 0 > w ? 0 : w, which is std::max(w, 0.0f) for every w (−0 and NaN too).
      w0 = _mm_max_ps(zero, w0);
      const __m128 sum = _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, _mm_loadu_ps(g[0] + i)),
                                               _mm_mul_ps(w1, _mm_loadu_ps(g[1] + i))),
                                    _mm_mul_ps(w2, _mm_loadu_ps(g[2] + i)));
      const __m128 norm = _mm_sqrt_ps(
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, w0), _mm_mul_ps(w1, w1)), _mm_mul_ps(w2, w2)));
      // to_tile's clamps: t < 0 ? 0 : t is max(0, t); t > last ? last : t is min(last, t).
      __m128 t = _mm_mul_ps(_mm_add_ps(_mm_div_ps(sum, norm), range), per_unit);
      t = _mm_min_ps(last, _mm_max_ps(zero, t));
      const __m128i node = _mm_cvttps_epi32(t);
      const __m128 fraction = _mm_sub_ps(t, _mm_cvtepi32_ps(node));
      alignas(16) int32_t nodes[4];
      alignas(16) float low[4], high[4];
      _mm_store_si128(reinterpret_cast<__m128i*>(nodes), node);
      for (int l = 0; l < 4; ++l) {
        low[l] = table[nodes[l]];
        high[l] = table[nodes[l] + (nodes[l] < kLastNode ? 1 : 0)];
      }
      const __m128 lo = _mm_load_ps(low);
      _mm_storeu_ps(out + i,
                    _mm_add_ps(lo, _mm_mul_ps(fraction, _mm_sub_ps(_mm_load_ps(high), lo))));
    }
  }
#endif
  for (; i < n; ++i) {
    const float u = static_cast<float>(a0 + i * p.a_step) * p.inv_period;
    out[i] = blend_pixel<kUpper, kSharpened>(tiles, u, p.v, g[0][i], g[1][i], g[2][i], p.sharpness);
  }
}

template <bool kSharpened>
void blend_segment(bool upper, const GaussianTiles& tiles, const float* const g[3], int32_t a0,
                   const SegmentParams& p, int n, float* out) {
  if (upper) {
    blend_segment<true, kSharpened>(tiles, g, a0, p, n, out);
  } else {
    blend_segment<false, kSharpened>(tiles, g, a0, p, n, out);
  }
}

// What a vertex gives one map row: its variant's Gaussianized row at (y + offset_y) mod H, and
// its offset along x.
struct VertexRow {
  int64_t c = 0, r = 0;
  bool valid = false;
  const float* samples = nullptr;
  int offset_x = 0;
};

}  // namespace

void render_stochastic_row_plain(const GaussianTiles& tiles, const MapOptions& o, int row,
                                 float* out) {
  const TriangleGrid grid = triangle_grid(effective_patch(o, tiles.width(), tiles.height()));
  const int64_t y = o.y + row;
  const bool sharpened = o.sharpness != 1.0f;
  for_each_triangle_run(o, grid, row, [&](const TriangleRun& run) {
    if (sharpened) {
      blend_run_plain<true>(tiles, run, o.x, y, o.seed, o.sharpness, out);
    } else {
      blend_run_plain<false>(tiles, run, o.x, y, o.seed, o.sharpness, out);
    }
  });
}

void render_stochastic_row(const GaussianTiles& tiles, const MapOptions& o, int row, float* out) {
  const TriangleGrid grid = triangle_grid(effective_patch(o, tiles.width(), tiles.height()));
  const int tw = tiles.width(), th = tiles.height();
  const int64_t y = o.y + row;
  const int64_t r0 = period_of(y, grid.row_height);
  const bool sharpened = o.sharpness != 1.0f;
  // A row's runs have their vertices on grid rows r0 and r0 + 1, in columns c and c + 1 with c
  // growing run by run: one entry per column parity and row holds each from its first run to its
  // last.
  VertexRow cache[4];
  auto vertex = [&](int64_t c, int64_t r) -> const VertexRow& {
    VertexRow& e = cache[(c & 1) * 2 + (r != r0 ? 1 : 0)];
    if (!e.valid || e.c != c || e.r != r) {
      const StochasticVertex v = stochastic_vertex(o.seed, c, r, tw, th, tiles.count());
      e = {c, r, true, tiles.gaussian(v.variant).row(periodic_index(y + v.offset_y, th)),
           v.offset_x};
    }
    return e;
  };
  for_each_triangle_run(o, grid, row, [&](const TriangleRun& run) {
    // (x + offset) mod W from x mod W, once per run: offset_x < W.
    const int x_in_tile = periodic_index(o.x + run.map_x, tw);
    const float* rows[3];
    int tx[3];
    for (int k = 0; k < 3; ++k) {
      const VertexRow& v = vertex(run.vertex_c[k], run.vertex_r[k]);
      rows[k] = v.samples;
      tx[k] = x_in_tile + v.offset_x;
      if (tx[k] >= tw) tx[k] -= tw;
    }
    SegmentParams p;
    p.inv_period = 1.0f / static_cast<float>(run.period);
    p.v = static_cast<float>(run.b) / static_cast<float>(run.a_step / 2);
    p.a_step = static_cast<int32_t>(run.a_step);
    p.sharpness = o.sharpness;
    auto a = static_cast<int32_t>(run.a0);
    for (int done = 0; done < run.length;) {
      int n = run.length - done;
      for (int k = 0; k < 3; ++k) n = std::min(n, tw - tx[k]);
      const float* g[3] = {rows[0] + tx[0], rows[1] + tx[1], rows[2] + tx[2]};
      float* at = out + run.map_x + done;
      if (sharpened) {
        blend_segment<true>(run.upper, tiles, g, a, p, n, at);
      } else {
        blend_segment<false>(run.upper, tiles, g, a, p, n, at);
      }
      done += n;
      a += n * p.a_step;
      for (int k = 0; k < 3; ++k) {
        tx[k] += n;
        if (tx[k] == tw) tx[k] = 0;
      }
    }
  });
}

}  // namespace blendtile
