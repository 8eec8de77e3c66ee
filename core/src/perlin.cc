#include "blendtile/perlin.h"

#include <cmath>
#include <string>
#include <vector>

#include "blendtile/hash.h"
#include "blendtile/parallel.h"
#include "blendtile/periodic.h"

namespace blendtile {
namespace {

struct Gradient {
  float x, y;
};

// 16 unit vectors at multiples of 22.5°: literal values, so every platform agrees.
constexpr Gradient kGradients[16] = {
    {1.000000000f, 0.000000000f},   {0.923879533f, 0.382683432f},   {0.707106781f, 0.707106781f},
    {0.382683432f, 0.923879533f},   {0.000000000f, 1.000000000f},   {-0.382683432f, 0.923879533f},
    {-0.707106781f, 0.707106781f},  {-0.923879533f, 0.382683432f},  {-1.000000000f, 0.000000000f},
    {-0.923879533f, -0.382683432f}, {-0.707106781f, -0.707106781f}, {-0.382683432f, -0.923879533f},
    {0.000000000f, -1.000000000f},  {0.382683432f, -0.923879533f},  {0.707106781f, -0.707106781f},
    {0.923879533f, -0.382683432f}};

constexpr int kMaxCells = 1 << 20;

inline float fade(float t) { return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f); }

inline const Gradient& gradient_at(int ix, int iy, uint64_t octave_seed) {
  const uint64_t h =
      hash_values({octave_seed, static_cast<uint64_t>(ix), static_cast<uint64_t>(iy)});
  return kGradients[h & 15];
}

// The per-point math, shared by the plain and the row-wise path so both give the same floats.
inline float mix_corners(const Gradient& g00, const Gradient& g10, const Gradient& g01,
                         const Gradient& g11, float tx, float ty, float fx, float fy) {
  const float n00 = g00.x * tx + g00.y * ty;
  const float n10 = g10.x * (tx - 1.0f) + g10.y * ty;
  const float n01 = g01.x * tx + g01.y * (ty - 1.0f);
  const float n11 = g11.x * (tx - 1.0f) + g11.y * (ty - 1.0f);
  const float nx0 = n00 + fx * (n10 - n00);
  const float nx1 = n01 + fx * (n11 - n01);
  return nx0 + fy * (nx1 - nx0);
}

// Lattice coordinate of pixel centre i of n pixels with `cells` cells: the cell and the offset.
struct LatticeCoord {
  int cell;     // in [0, cells)
  float t;      // in [0, 1)
  float faded;  // fade(t)
};
inline LatticeCoord lattice_coord(double u, int cells) {
  const double f = std::floor(u);
  const float t = static_cast<float>(u - f);
  return {periodic_index(static_cast<int64_t>(f), cells), t, fade(t)};
}
inline double pixel_to_lattice(int i, int cells, int n) {
  return (i + 0.5) * static_cast<double>(cells) / n;
}

// line[x] += amp · mix_corners(g00, g10, g01, g11, tx[x], cy.t, fx[x], cy.faded) for x in
// [begin, end): the same products and sums in the same order as mix_corners, with the terms
// constant over the span taken out of the loop, so the floats are mix_corners' exactly.
void mix_span(const Gradient& g00, const Gradient& g10, const Gradient& g01, const Gradient& g11,
              const LatticeCoord& cy, float amp, const float* __restrict tx,
              const float* __restrict fx, int begin, int end, float* __restrict line) {
  const float ty = cy.t, fy = cy.faded;
  const float c00 = g00.y * ty, c10 = g10.y * ty;
  const float c01 = g01.y * (ty - 1.0f), c11 = g11.y * (ty - 1.0f);
  const float a00 = g00.x, a10 = g10.x, a01 = g01.x, a11 = g11.x;
  for (int x = begin; x < end; ++x) {
    const float t = tx[x], f = fx[x];
    const float n00 = a00 * t + c00;
    const float n10 = a10 * (t - 1.0f) + c10;
    const float n01 = a01 * t + c01;
    const float n11 = a11 * (t - 1.0f) + c11;
    const float nx0 = n00 + f * (n10 - n00);
    const float nx1 = n01 + f * (n11 - n01);
    line[x] += amp * (nx0 + fy * (nx1 - nx0));
  }
}

}  // namespace

Status validate(const PerlinOptions& o) {
  if (o.frequency < 1 || o.frequency > 4096) {
    return Status::InvalidArgument("frequency", "must be an integer from 1 to 4096");
  }
  if (o.octaves < 1 || o.octaves > 16) {
    return Status::InvalidArgument("octaves", "must be an integer from 1 to 16");
  }
  if (o.lacunarity < 2 || o.lacunarity > 8) {
    return Status::InvalidArgument("lacunarity",
                                   "must be an integer from 2 to 8, so every octave tiles");
  }
  if (!(o.gain > 0.0 && o.gain <= 1.0)) {
    return Status::InvalidArgument("gain", "must be a number in (0, 1]");
  }
  double top = o.frequency * std::pow(static_cast<double>(o.lacunarity), o.octaves - 1);
  if (top > kMaxCells) {
    return Status::InvalidArgument("octaves",
                                   "frequency × lacunarity^(octaves−1) must stay at most " +
                                       std::to_string(kMaxCells) + " cells");
  }
  return Status::Ok();
}

int perlin_cells_x(const PerlinOptions& o, int octave) {
  int cells = o.frequency;
  for (int i = 0; i < octave; ++i) cells *= o.lacunarity;
  return cells;
}

int perlin_cells_y(const PerlinOptions& o, int octave, int width, int height) {
  const int base =
      std::max(1, static_cast<int>(std::lround(static_cast<double>(o.frequency) * height / width)));
  int cells = base;
  for (int i = 0; i < octave; ++i) cells *= o.lacunarity;
  return cells;
}

uint64_t perlin_octave_seed(uint64_t seed, int octave) {
  return hash_values({0x7065726c696eULL /* "perlin" */, seed, static_cast<uint64_t>(octave)});
}

float perlin_noise(double u, double v, int cells_x, int cells_y, uint64_t octave_seed) {
  const LatticeCoord cx = lattice_coord(u, cells_x);
  const LatticeCoord cy = lattice_coord(v, cells_y);
  const int x1 = cx.cell + 1 == cells_x ? 0 : cx.cell + 1;
  const int y1 = cy.cell + 1 == cells_y ? 0 : cy.cell + 1;
  return mix_corners(gradient_at(cx.cell, cy.cell, octave_seed),
                     gradient_at(x1, cy.cell, octave_seed), gradient_at(cx.cell, y1, octave_seed),
                     gradient_at(x1, y1, octave_seed), cx.t, cy.t, cx.faded, cy.faded);
}

Result<Plane> perlin_fbm(const PerlinOptions& o, int width, int height) {
  BLENDTILE_RETURN_IF_ERROR(validate(o));
  if (width < 2 || height < 2 || width > 65536 || height > 65536) {
    return Status::InvalidArgument("size", "Perlin tiles must be 2 to 65536 pixels on each side");
  }
  Plane out(width, height);
  double amplitude = 1.0;
  for (int octave = 0; octave < o.octaves; ++octave, amplitude *= o.gain) {
    const int cells_x = perlin_cells_x(o, octave);
    const int cells_y = perlin_cells_y(o, octave, width, height);
    const uint64_t octave_seed = perlin_octave_seed(o.seed, octave);
    const float amp = static_cast<float>(amplitude);

    // Per-column and per-row lattice coordinates: the grid is regular, so compute them once.
    // Columns are kept as arrays of t and fade(t), and as spans of pixels sharing a cell, so the
    // inner loop runs over a span with its four gradients fixed and vectorizes.
    std::vector<float> tx(width), fx(width);
    struct Span {
      int cell, begin, end;
    };
    std::vector<Span> spans;
    for (int x = 0; x < width; ++x) {
      const LatticeCoord c = lattice_coord(pixel_to_lattice(x, cells_x, width), cells_x);
      tx[x] = c.t;
      fx[x] = c.faded;
      if (spans.empty() || spans.back().cell != c.cell) spans.push_back({c.cell, x, x});
      spans.back().end = x + 1;
    }
    std::vector<LatticeCoord> ys(height);
    for (int y = 0; y < height; ++y)
      ys[y] = lattice_coord(pixel_to_lattice(y, cells_y, height), cells_y);

    parallel_for(height, 16, [&](int begin, int end) {
      // Gradients of the two lattice rows around the current pixel row, one per cell column.
      std::vector<Gradient> row0(cells_x), row1(cells_x);
      int cached_cell = -1;
      for (int y = begin; y < end; ++y) {
        const LatticeCoord& cy = ys[y];
        if (cy.cell != cached_cell) {
          const int y1 = cy.cell + 1 == cells_y ? 0 : cy.cell + 1;
          for (int i = 0; i < cells_x; ++i) {
            row0[i] = gradient_at(i, cy.cell, octave_seed);
            row1[i] = gradient_at(i, y1, octave_seed);
          }
          cached_cell = cy.cell;
        }
        float* line = out.row(y);
        for (const Span& span : spans) {
          const int x1 = span.cell + 1 == cells_x ? 0 : span.cell + 1;
          mix_span(row0[span.cell], row0[x1], row1[span.cell], row1[x1], cy, amp, tx.data(),
                   fx.data(), span.begin, span.end, line);
        }
      }
    });
  }
  return out;
}

}  // namespace blendtile
