#include "blendtile/shade.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <numbers>

#if defined(__SSE2__) && defined(__x86_64__)
#include <immintrin.h>
#endif

#include "blendtile/blend.h"
#include "blendtile/map_layout.h"
#include "blendtile/parallel.h"
#include "blendtile/periodic.h"
#include "blendtile/quantize.h"

namespace blendtile {
namespace {

constexpr const char* kNames[] = {"ramp", "marble", "wood", "clouds", "normal"};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

Status bad_stop(std::string_view stop, const std::string& why) {
  std::string detail = "stop '";
  detail.append(stop.substr(0, 40)).append("' ").append(why);
  detail += "; stops are pos:rrggbb pairs, comma-separated, positions ascending in [0, 1]";
  return Status::InvalidArgument("stops", detail);
}

Result<ColorStop> parse_stop(std::string_view text) {
  const size_t colon = text.find(':');
  if (colon == std::string_view::npos) return bad_stop(text, "has no ':'");
  ColorStop stop;
  const char* begin = text.data();
  const char* end = begin + colon;
  const auto [p, ec] = std::from_chars(begin, end, stop.pos);
  if (ec != std::errc() || p != end) return bad_stop(text, "has no number before ':'");
  if (!(stop.pos >= 0.0 && stop.pos <= 1.0)) return bad_stop(text, "is not in [0, 1]");
  const std::string_view hex = text.substr(colon + 1);
  if (hex.size() != 6) return bad_stop(text, "needs 6 hex digits after ':'");
  for (int k = 0; k < 3; ++k) {
    const int hi = hex_digit(hex[2 * k]), lo = hex_digit(hex[2 * k + 1]);
    if (hi < 0 || lo < 0) return bad_stop(text, "needs 6 hex digits after ':'");
    stop.rgb[k] = static_cast<float>(hi * 16 + lo) / 255.0f;
  }
  return stop;
}

std::vector<ColorStop> stops_of(std::string_view text) {
  Result<std::vector<ColorStop>> stops = parse_stops(text);
  return stops.ok() ? *stops : std::vector<ColorStop>{};
}

// Whether all variants have the same first and last rows and columns, bit for bit: then a
// neighbour across a cell's edge is the value the cell's own variant wraps to.
bool edges_shared(std::span<const Plane> variants) {
  const Plane& first = variants[0];
  const int w = first.width(), h = first.height();
  for (const Plane& v : variants.subspan(1)) {
    for (int y : {0, h - 1}) {
      if (std::memcmp(v.row(y), first.row(y), sizeof(float) * w) != 0) return false;
    }
    for (int y = 0; y < h; ++y) {
      for (int x : {0, w - 1}) {
        if (std::memcmp(v.row(y) + x, first.row(y) + x, sizeof(float)) != 0) return false;
      }
    }
  }
  return true;
}

// sin² of π i / n for i in [0, n): a period of n, and continuous across it.
double sin_squared(int64_t i, int n) {
  const double s = std::sin(std::numbers::pi * static_cast<double>(i) / n);
  return s * s;
}

}  // namespace

const char* shade_function_name(ShadeFunction f) { return kNames[static_cast<int>(f)]; }

bool shade_function_from_name(std::string_view name, ShadeFunction* f) {
  for (int i = 0; i < 5; ++i) {
    if (name == kNames[i]) {
      *f = static_cast<ShadeFunction>(i);
      return true;
    }
  }
  return false;
}

Result<std::vector<ColorStop>> parse_stops(std::string_view text) {
  std::vector<ColorStop> stops;
  size_t pos = 0;
  while (true) {
    const size_t comma = std::min(text.find(',', pos), text.size());
    if (static_cast<int>(stops.size()) == kMaxColorStops) {
      return Status::InvalidArgument(
          "stops", "at most " + std::to_string(kMaxColorStops) + " stops are allowed");
    }
    BLENDTILE_ASSIGN_OR_RETURN(ColorStop stop, parse_stop(text.substr(pos, comma - pos)));
    if (!stops.empty() && stop.pos < stops.back().pos) {
      return bad_stop(text.substr(pos, comma - pos), "comes before the stop ahead of it");
    }
    stops.push_back(stop);
    if (comma == text.size()) break;
    pos = comma + 1;
  }
  return stops;
}

std::string stops_text(std::span<const ColorStop> stops) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text;
  for (const ColorStop& s : stops) {
    if (!text.empty()) text += ',';
    char number[32];
    const auto [end, ec] = std::to_chars(number, number + sizeof number, s.pos);
    text.append(number, end).append(":");
    for (float c : s.rgb) {
      const int byte = static_cast<int>(std::lround(c * 255.0f));
      text += kHex[byte >> 4];
      text += kHex[byte & 15];
    }
  }
  return text;
}

int default_shade_frequency(ShadeFunction f) {
  return f == ShadeFunction::kMarble ? 4 : f == ShadeFunction::kWood ? 8 : 0;
}

double default_shade_strength(ShadeFunction f) {
  switch (f) {
    case ShadeFunction::kMarble:
      return 1.0;
    case ShadeFunction::kWood:
      return 0.5;
    case ShadeFunction::kNormal:
      return 4.0;
    default:
      return 0.0;
  }
}

std::vector<ColorStop> default_stops(ShadeFunction f) {
  switch (f) {
    case ShadeFunction::kMarble:
      return stops_of("0:2a2a33,0.15:7a7680,0.4:dcd8d0,1:f7f5f0");
    case ShadeFunction::kWood:
      return stops_of("0:d9a86c,0.7:a8733f,1:6b3d17");
    case ShadeFunction::kClouds:
      return stops_of("0:3d78d8,1:ffffff");
    case ShadeFunction::kNormal:
      return {};
    default:
      return stops_of("0:000000,1:ffffff");
  }
}

ShadeOptions resolved(const ShadeOptions& o) {
  ShadeOptions r = o;
  if (r.frequency == 0) r.frequency = default_shade_frequency(r.function);
  if (r.strength < 0) r.strength = default_shade_strength(r.function);
  if (r.stops.empty()) r.stops = default_stops(r.function);
  return r;
}

bool shade_option_applies(ShadeFunction f, std::string_view name) {
  using enum ShadeFunction;
  if (name == "stops") return f != kNormal;
  if (name == "frequency") return f == kMarble || f == kWood;
  if (name == "strength") return f == kMarble || f == kWood || f == kNormal;
  if (name == "cover" || name == "softness") return f == kClouds;
  if (name == "convention") return f == kNormal;
  return false;
}

Status validate(const ShadeOptions& o) {
  if (o.stops.size() > static_cast<size_t>(kMaxColorStops) ||
      !std::is_sorted(o.stops.begin(), o.stops.end(),
                      [](const ColorStop& a, const ColorStop& b) { return a.pos < b.pos; }) ||
      std::any_of(o.stops.begin(), o.stops.end(),
                  [](const ColorStop& s) { return !(s.pos >= 0 && s.pos <= 1); })) {
    return Status::InvalidArgument("stops", "must be 1 to 32 stops, positions ascending in [0, 1]");
  }
  if (o.frequency != 0 && (o.frequency < kMinShadeFrequency || o.frequency > kMaxShadeFrequency)) {
    return Status::InvalidArgument("frequency", "must be an integer from 1 to 256");
  }
  if (!(o.strength <= kMaxShadeStrength) || (o.strength < 0 && o.strength != -1)) {
    return Status::InvalidArgument("strength", "must be a number in [0, 1000]");
  }
  if (!(o.cover >= 0 && o.cover <= 1)) {
    return Status::InvalidArgument("cover", "must be a number in [0, 1]");
  }
  if (!(o.softness >= 0 && o.softness <= 1)) {
    return Status::InvalidArgument("softness", "must be a number in [0, 1]");
  }
  return Status::Ok();
}

std::array<float, 3> ramp_color(std::span<const ColorStop> stops, float v) {
  if (!(v > static_cast<float>(stops.front().pos))) return stops.front().rgb;
  for (size_t i = 0; i + 1 < stops.size(); ++i) {
    const float p0 = static_cast<float>(stops[i].pos), p1 = static_cast<float>(stops[i + 1].pos);
    if (v < p1) {
      const float t = (v - p0) / (p1 - p0);
      std::array<float, 3> c;
      for (int k = 0; k < 3; ++k)
        c[k] = stops[i].rgb[k] + (stops[i + 1].rgb[k] - stops[i].rgb[k]) * t;
      return c;
    }
  }
  return stops.back().rgb;
}

ShadeRows::ShadeRows(std::span<const Plane> variants, const MapOptions& map,
                     const ShadeOptions& shade, std::shared_ptr<const GaussianTiles> gaussian,
                     int64_t max_shaded_tile_samples)
    : variants_(variants),
      map_(map),
      shade_(resolved(shade)),
      colours_(shade_),
      tile_width_(variants[0].width()),
      tile_height_(variants[0].height()) {
  MapOptions source = map;
  if (shade_.function == ShadeFunction::kNormal) {
    source.width += 2;
    source.height += 2;
    source.x -= 1;
    source.y -= 1;
  }
  source_ = std::make_unique<MapRows>(variants, source, std::move(gaussian));
  const int64_t samples = int64_t{tile_width_} * tile_height_ * variants.size();
  const bool shade_tiles = shades_from_tiles(map, samples) && samples <= max_shaded_tile_samples;
  const size_t tile_floats = size_t(tile_width_) * tile_height_ * kShadeChannels;
  if (shade_.function == ShadeFunction::kNormal) {
    if (!shade_tiles) return;
    // Each variant's normals with its own pixels as neighbours: right inside the cell, and at its
    // edges when the variants share them; else rows() recomputes the edges from their real
    // neighbours.
    edges_apart_ = !edges_shared(variants);
    allocate_shaded_tiles(tile_floats * variants.size());
    parallel_for(static_cast<int>(variants.size()) * tile_height_, 64, [&](int begin, int end) {
      std::vector<float> above(tile_width_ + 2), row(tile_width_ + 2), below(tile_width_ + 2);
      for (int r = begin; r < end; ++r) {
        const int v = r / tile_height_, ty = r % tile_height_;
        for (int x = -1; x <= tile_width_; ++x) {
          above[x + 1] = variants[v].at_periodic(x, ty - 1);
          row[x + 1] = variants[v].at_periodic(x, ty);
          below[x + 1] = variants[v].at_periodic(x, ty + 1);
        }
        normal_row(
            above.data(), row.data(), below.data(), tile_width_,
            shaded_tiles_.data() + tile_floats * v + size_t(ty) * tile_width_ * kShadeChannels);
      }
    });
    return;
  }
  column_.resize(map.width);
  for (int i = 0; i < map.width; ++i)
    column_[i] = column_of(periodic_index(map.x + i, tile_width_));
  tile_column_.resize(tile_width_);
  for (int x = 0; x < tile_width_; ++x) tile_column_[x] = column_of(x);
  // A cells map shows each variant at its own tile coordinates, so its shaded rows are the
  // shaded variants' rows: shade those once (the same operations on the same values, so the same
  // floats) and copy, as the map itself does.
  if (!shade_tiles) return;
  allocate_shaded_tiles(tile_floats * variants.size());
  parallel_for(static_cast<int>(variants.size()) * tile_height_, 64, [&](int begin, int end) {
    for (int r = begin; r < end; ++r) {
      const int v = r / tile_height_, ty = r % tile_height_;
      shade_row(variants[v].row(ty), tile_column_.data(), tile_width_, ty,
                shaded_tiles_.data() + tile_floats * v + size_t(ty) * tile_width_ * kShadeChannels);
    }
  });
}

float ShadeRows::column_of(int64_t tile_x) const {
  if (shade_.function == ShadeFunction::kMarble) {
    return static_cast<float>(shade_.frequency * static_cast<double>(tile_x) / tile_width_);
  }
  if (shade_.function == ShadeFunction::kWood) {
    return static_cast<float>(sin_squared(tile_x, tile_width_));
  }
  return 0.0f;
}

ShadeRows::~ShadeRows() = default;

void ShadeRows::allocate_shaded_tiles(size_t floats) {
  // Not zero-filled first: the shading writes every float, and its threads page the memory in.
  shaded_storage_ = std::make_unique_for_overwrite<float[]>(floats);
  shaded_tiles_ = {shaded_storage_.get(), floats};
}

// std::floor(x), in operations SSE2 has (it has no rounding to an integer below), so that the
// loops calling it vectorize: a float of magnitude 2^23 or more is an integer already. The same
// value as std::floor but for −0, which gives +0 (and the colour of x − floor(x) is the same).
inline float floor_of(float x) {
  const bool small = std::abs(x) < 8388608.0f;
  const float near = small ? x : 0.0f;  // in int32's range
  const float t = static_cast<float>(static_cast<int32_t>(near));
  const float below = t - (t > near ? 1.0f : 0.0f);
  return small ? below : x;
}

void ShadeRows::value_row(const float* m, const float* column, int width, int64_t y,
                          float* u) const {
  switch (shade_.function) {
    case ShadeFunction::kMarble: {
      const float k = static_cast<float>(shade_.strength);
      for (int i = 0; i < width; ++i) {
        const float turns = column[i] + k * m[i];
        u[i] = turns - floor_of(turns);
      }
      break;
    }
    case ShadeFunction::kWood: {
      const float row =
          static_cast<float>(sin_squared(periodic_index(y, tile_height_), tile_height_));
      const float f = static_cast<float>(shade_.frequency), k = static_cast<float>(shade_.strength);
      for (int i = 0; i < width; ++i) {
        const float ring = f * std::sqrt(0.5f * (column[i] + row)) + k * m[i];
        u[i] = ring - floor_of(ring);
      }
      break;
    }
    default:  // ramp and clouds: the map value itself, clamped
      for (int i = 0; i < width; ++i) u[i] = std::clamp(m[i], 0.0f, 1.0f);
  }
}

ShadeColours::ShadeColours(const ShadeOptions& options) {
  ShadeOptions o = resolved(options);
  // Normal colours no value: its table is the grey ramp's, so that of() is defined, unused.
  if (o.function == ShadeFunction::kNormal) o = resolved(ShadeOptions{});
  // The colour of each u in [0, 1] on a grid of kLutSteps: the ramp of u, or for marble of
  // ½ + ½ sin(2πu) (u the phase in turns), for clouds of the soft threshold of u.
  const BlendOptions threshold{1.0 - o.cover, o.softness};
  lut_.resize(3 * (kLutSteps + 1));
  for (int i = 0; i <= kLutSteps; ++i) {
    const double u = static_cast<double>(i) / kLutSteps;
    float v = static_cast<float>(u);
    if (o.function == ShadeFunction::kMarble) {
      v = static_cast<float>(0.5 + 0.5 * std::sin(2.0 * std::numbers::pi * u));
    } else if (o.function == ShadeFunction::kClouds) {
      v = blend_weight(v, threshold);
    }
    const std::array<float, 3> c = ramp_color(o.stops, v);
    std::copy(c.begin(), c.end(), lut_.begin() + 3 * i);
  }
}

std::array<float, 3> ShadeColours::of(float u) const {
  std::array<float, 3> c;
  put(u, c.data());
  return c;
}

void ShadeRows::shade_row(const float* m, const float* column, int width, int64_t y,
                          float* out) const {
  constexpr int kBlock = 256;  // values at a time, on the stack
  float u[kBlock];
  for (int at = 0; at < width; at += kBlock) {
    const int n = std::min(kBlock, width - at);
    value_row(m + at, column + at, n, y, u);
    for (int i = 0; i < n; ++i) colours_.put(u[i], out + 3 * (at + i));
  }
}

// n = (−s ∂h/∂x, ±s ∂h/∂y, 1) normalized, with central differences in pixels: the image's y runs
// down, so OpenGL's +Y up takes +s ∂h/∂y and DirectX's +Y down −s ∂h/∂y. One function for every
// path, so they give the same floats.
inline void normal_pixel(float left, float right, float up, float down, float s, float sy,
                         float* out) {
  const float nx = -s * 0.5f * (right - left);
  const float ny = sy * 0.5f * (down - up);
  const float inv = 1.0f / std::sqrt(nx * nx + ny * ny + 1.0f);
  out[0] = 0.5f * (nx * inv + 1.0f);
  out[1] = 0.5f * (ny * inv + 1.0f);
  out[2] = 0.5f * (inv + 1.0f);
}

// normal_pixel's s and sy for `shade`: its strength, and the strength signed by its convention.
struct NormalScales {
  float s, sy;
};
inline NormalScales normal_scales(const ShadeOptions& shade) {
  const float s = static_cast<float>(shade.strength);
  return {s, shade.convention == NormalConvention::kOpenGl ? s : -s};
}

namespace {

#if defined(__SSE2__) && defined(__x86_64__)
// Four pixels' x, y and z stored interleaved by shuffles: x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3.
inline void store_interleaved(__m128 x, __m128 y, __m128 z, float* to) {
  const __m128 xy01 = _mm_unpacklo_ps(x, y);                           // x0 y0 x1 y1
  const __m128 xy23 = _mm_unpackhi_ps(x, y);                           // x2 y2 x3 y3
  const __m128 z0x1 = _mm_shuffle_ps(z, x, _MM_SHUFFLE(1, 1, 0, 0));   // z0 z0 x1 x1
  const __m128 z1223 = _mm_shuffle_ps(z, z, _MM_SHUFFLE(3, 2, 2, 1));  // z1 z2 z2 z3
  _mm_storeu_ps(to, _mm_shuffle_ps(xy01, z0x1, _MM_SHUFFLE(2, 0, 1, 0)));
  const __m128 y1z1 = _mm_shuffle_ps(xy01, z1223, _MM_SHUFFLE(0, 0, 3, 3));  // y1 y1 z1 z1
  _mm_storeu_ps(to + 4, _mm_shuffle_ps(y1z1, xy23, _MM_SHUFFLE(1, 0, 2, 0)));
  const __m128 z2x3 = _mm_shuffle_ps(z1223, xy23, _MM_SHUFFLE(2, 2, 1, 1));  // z2 z2 x3 x3
  const __m128 y3z3 = _mm_shuffle_ps(xy23, z, _MM_SHUFFLE(3, 3, 3, 3));      // y3 y3 z3 z3
  _mm_storeu_ps(to + 8, _mm_shuffle_ps(z2x3, y3z3, _MM_SHUFFLE(2, 0, 2, 0)));
}

// normal_pixel four pixels at a time, its operations in its order (IEEE square root and
// division): the same floats where scalar float maths is SSE too (x86-64). Returns the pixels
// done.
int normal_pixels_sse(const float* above, const float* m, const float* below, int width, float s,
                      float sy, float* out) {
  const __m128 hx = _mm_set1_ps(-s * 0.5f), hy = _mm_set1_ps(sy * 0.5f);
  const __m128 one = _mm_set1_ps(1.0f), half = _mm_set1_ps(0.5f);
  int i = 0;
  for (; i + 4 <= width; i += 4) {
    const __m128 nx = _mm_mul_ps(hx, _mm_sub_ps(_mm_loadu_ps(m + i + 2), _mm_loadu_ps(m + i)));
    const __m128 ny =
        _mm_mul_ps(hy, _mm_sub_ps(_mm_loadu_ps(below + i + 1), _mm_loadu_ps(above + i + 1)));
    const __m128 length =
        _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, nx), _mm_mul_ps(ny, ny)), one));
    const __m128 inv = _mm_div_ps(one, length);
    store_interleaved(_mm_mul_ps(half, _mm_add_ps(_mm_mul_ps(nx, inv), one)),
                      _mm_mul_ps(half, _mm_add_ps(_mm_mul_ps(ny, inv), one)),
                      _mm_mul_ps(half, _mm_add_ps(inv, one)), out + 3 * i);
  }
  return i;
}

// normal_pixel's x, y and z of eight pixels from `i` on, where the processor has AVX: its square
// root and division take half the time a pixel. Its 256-bit operations round as the 128-bit
// ones, and nothing is contracted into a fused multiply-add (-ffp-contract=off, CMakeLists.txt):
// the same floats.
struct Normals8 {
  __m256 x, y, z;
};
__attribute__((target("avx"))) inline Normals8 normals_avx(const float* above, const float* m,
                                                           const float* below, int i, __m256 hx,
                                                           __m256 hy) {
  const __m256 one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f);
  const __m256 nx =
      _mm256_mul_ps(hx, _mm256_sub_ps(_mm256_loadu_ps(m + i + 2), _mm256_loadu_ps(m + i)));
  const __m256 ny = _mm256_mul_ps(
      hy, _mm256_sub_ps(_mm256_loadu_ps(below + i + 1), _mm256_loadu_ps(above + i + 1)));
  const __m256 length = _mm256_sqrt_ps(
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(nx, nx), _mm256_mul_ps(ny, ny)), one));
  const __m256 inv = _mm256_div_ps(one, length);
  return {_mm256_mul_ps(half, _mm256_add_ps(_mm256_mul_ps(nx, inv), one)),
          _mm256_mul_ps(half, _mm256_add_ps(_mm256_mul_ps(ny, inv), one)),
          _mm256_mul_ps(half, _mm256_add_ps(inv, one))};
}

// normal_pixels_sse's floats eight pixels at a time, by normals_avx.
__attribute__((target("avx"))) int normal_pixels_avx(const float* above, const float* m,
                                                     const float* below, int width, float s,
                                                     float sy, float* out) {
  const __m256 hx = _mm256_set1_ps(-s * 0.5f), hy = _mm256_set1_ps(sy * 0.5f);
  int i = 0;
  for (; i + 8 <= width; i += 8) {
    const Normals8 n = normals_avx(above, m, below, i, hx, hy);
    store_interleaved(_mm256_castps256_ps128(n.x), _mm256_castps256_ps128(n.y),
                      _mm256_castps256_ps128(n.z), out + 3 * i);
    store_interleaved(_mm256_extractf128_ps(n.x, 1), _mm256_extractf128_ps(n.y, 1),
                      _mm256_extractf128_ps(n.z, 1), out + 3 * (i + 4));
  }
  return i;
}

// Eight samples quantized as quantize_u8 does (clamped to [0, 1], × 255, + ½, truncated; NaN 0,
// as max(NaN, 0) is 0), in 16-bit words.
__attribute__((target("avx"))) inline __m128i quantized_words_avx(__m256 v) {
  const __m256i q = _mm256_cvttps_epi32(_mm256_add_ps(
      _mm256_mul_ps(_mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0f)),
                    _mm256_set1_ps(255.0f)),
      _mm256_set1_ps(0.5f)));
  return _mm_packs_epi32(_mm256_castsi256_si128(q), _mm256_extractf128_si256(q, 1));
}

// normals_avx's pixels stored as quantize_u8 stores them, eight pixels' 24 bytes by two
// byte shuffles each: no floats stored, none read again.
__attribute__((target("avx"))) int normal_bytes_avx(const float* above, const float* m,
                                                    const float* below, int width, float s,
                                                    float sy, uint8_t* out) {
  const __m256 hx = _mm256_set1_ps(-s * 0.5f), hy = _mm256_set1_ps(sy * 0.5f);
  // Bytes 0–7 of xy are x0 … x7, 8–15 y0 … y7; z's 0–7 z0 … z7. -1 takes a zero.
  const __m128i xy_first = _mm_setr_epi8(0, 8, -1, 1, 9, -1, 2, 10, -1, 3, 11, -1, 4, 12, -1, 5);
  const __m128i z_first = _mm_setr_epi8(-1, -1, 0, -1, -1, 1, -1, -1, 2, -1, -1, 3, -1, -1, 4, -1);
  const __m128i xy_last =
      _mm_setr_epi8(13, -1, 6, 14, -1, 7, 15, -1, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i z_last = _mm_setr_epi8(-1, 5, -1, -1, 6, -1, -1, 7, -1, -1, -1, -1, -1, -1, -1, -1);
  int i = 0;
  for (; i + 8 <= width; i += 8) {
    const auto [x, y, z] = normals_avx(above, m, below, i, hx, hy);
    const __m128i xy = _mm_packus_epi16(quantized_words_avx(x), quantized_words_avx(y));
    const __m128i z_words = quantized_words_avx(z);
    const __m128i zz = _mm_packus_epi16(z_words, z_words);
    uint8_t* to = out + 3 * i;
    _mm_storeu_si128(reinterpret_cast<__m128i*>(to),
                     _mm_or_si128(_mm_shuffle_epi8(xy, xy_first), _mm_shuffle_epi8(zz, z_first)));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(to + 16),
                     _mm_or_si128(_mm_shuffle_epi8(xy, xy_last), _mm_shuffle_epi8(zz, z_last)));
  }
  return i;
}

// Static initializers may run before the compiler's own, which __builtin_cpu_supports reads.
const bool kHasAvx = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx") != 0;
}();
#endif

}  // namespace

void ShadeRows::normal_row(const float* above, const float* m, const float* below, int width,
                           float* out) const {
  const auto [s, sy] = normal_scales(shade_);
  int i = 0;
#if defined(__SSE2__) && defined(__x86_64__)
  // A plain path (normal_pixel) and fast paths beside it, which give its floats.
  if (normal_path_ == NormalPath::kFastest && kHasAvx) {
    i = normal_pixels_avx(above, m, below, width, s, sy, out);
  }
  if (normal_path_ != NormalPath::kPlain) {
    i += normal_pixels_sse(above + i, m + i, below + i, width - i, s, sy, out + 3 * i);
  }
#endif
  for (; i < width; ++i) {
    normal_pixel(m[i], m[i + 2], above[i + 1], below[i + 1], s, sy, out + 3 * i);
  }
}

void ShadeRows::normal_row_u8(const float* above, const float* m, const float* below, int width,
                              uint8_t* out) const {
  int i = 0;
#if defined(__SSE2__) && defined(__x86_64__)
  if (normal_path_ == NormalPath::kFastest && kHasAvx) {
    const auto [s, sy] = normal_scales(shade_);
    i = normal_bytes_avx(above, m, below, width, s, sy, out);
  }
#endif
  // The rest (all of it but by AVX) as normal_row's floats, a block at a time, then quantized.
  constexpr int kBlock = 64;
  float floats[3 * kBlock];
  for (; i < width; i += kBlock) {
    const int n = std::min(kBlock, width - i);
    normal_row(above + i, m + i, below + i, n, floats);
    for (int k = 0; k < 3 * n; ++k) out[3 * i + k] = quantize_u8(floats[k]);
  }
}

namespace {

// Calls each(r, above, m, below) for r = begin … end − 1 in order with the source's rows r,
// r + 1 and r + 2 (a normal map's source is one pixel larger on every side: the map's rows r − 1,
// r and r + 1), each rendered once into a ring of three.
template <class Each>
void for_each_normal_row(const MapRows& source, int width, int begin, int end, const Each& each) {
  const size_t source_width = static_cast<size_t>(width) + 2;
  std::vector<float> ring(3 * source_width);
  auto source_row = [&](int r) { return ring.data() + size_t((r - begin) % 3) * source_width; };
  source.row(begin, source_row(begin));
  source.row(begin + 1, source_row(begin + 1));
  for (int r = begin; r < end; ++r) {
    source.row(r + 2, source_row(r + 2));
    each(r, source_row(r), source_row(r + 1), source_row(r + 2));
  }
}

}  // namespace

// The normal at plane (x, y) of a cells map, its neighbours read from the cells they are in.
void ShadeRows::normal_at(int64_t x, int64_t y, float* out) const {
  const int variants = static_cast<int>(variants_.size());
  auto height = [&](int64_t px, int64_t py) {
    const int v =
        cell_variant(map_.seed, period_of(px, tile_width_), period_of(py, tile_height_), variants);
    return variants_[v].at_periodic(px, py);
  };
  const auto [s, sy] = normal_scales(shade_);
  normal_pixel(height(x - 1, y), height(x + 1, y), height(x, y - 1), height(x, y + 1), s, sy, out);
}

void ShadeRows::rows(int begin, int end, const RowPut& put) const {
  std::vector<float> row(static_cast<size_t>(map_.width) * kShadeChannels);
  if (shade_.function == ShadeFunction::kNormal && shaded_tiles_.empty()) {
    for_each_normal_row(*source_, map_.width, begin, end,
                        [&](int r, const float* above, const float* m, const float* below) {
                          normal_row(above, m, below, map_.width, row.data());
                          put(r, row.data());
                        });
    return;
  }
  if (shaded_tiles_.empty()) {
    std::vector<float> m(map_.width);  // once a range, not a row
    for (int r = begin; r < end; ++r) {
      colour_row(r, m.data(), row.data());
      put(r, row.data());
    }
    return;
  }
  for (int r = begin; r < end; ++r) {
    rows(r, r + 1, row.data());
    put(r, row.data());
  }
}

void ShadeRows::rows_u8(int begin, int end, const RowBytesAt& at) const {
  if (shade_.function == ShadeFunction::kNormal && shaded_tiles_.empty()) {
    for_each_normal_row(*source_, map_.width, begin, end,
                        [&](int r, const float* above, const float* m, const float* below) {
                          normal_row_u8(above, m, below, map_.width, at(r));
                        });
    return;
  }
  const size_t samples = static_cast<size_t>(map_.width) * kShadeChannels;
  rows(begin, end, [&](int r, const float* row) {
    uint8_t* out = at(r);
    for (size_t i = 0; i < samples; ++i) out[i] = quantize_u8(row[i]);
  });
}

void ShadeRows::rows(int begin, int end, float* out) const {
  const size_t out_row = static_cast<size_t>(map_.width) * kShadeChannels;
  if (shade_.function == ShadeFunction::kNormal && shaded_tiles_.empty()) {
    rows(begin, end, [&](int r, const float* row) {
      std::copy_n(row, out_row, out + size_t(r - begin) * out_row);
    });
    return;
  }
  if (!shaded_tiles_.empty()) {
    const size_t tile_floats = size_t(tile_width_) * tile_height_ * kShadeChannels;
    const int variants = static_cast<int>(shaded_tiles_.size() / tile_floats);
    for (int r = begin; r < end; ++r) {
      const int ty = map_tile_row(map_, tile_height_, r);
      float* row = out + size_t(r - begin) * out_row;
      for_each_cell_run(map_, tile_width_, tile_height_, variants, r,
                        [&](int variant, int tx, int length, int x) {
                          const float* from = shaded_tiles_.data() + tile_floats * variant +
                                              (size_t(ty) * tile_width_ + tx) * kShadeChannels;
                          std::copy_n(from, size_t(length) * kShadeChannels,
                                      row + size_t(x) * kShadeChannels);
                          if (!edges_apart_) return;
                          // The cell's edges: their neighbours across the edge are another
                          // cell's.
                          const int64_t y = map_.y + r;
                          const bool edge_row = ty == 0 || ty == tile_height_ - 1;
                          for (int i = 0; i < length; ++i) {
                            if (!edge_row && i == 1 && length > 2) i = length - 1;
                            const int t = tx + i;
                            if (edge_row || t == 0 || t == tile_width_ - 1) {
                              normal_at(map_.x + x + i, y, row + size_t(x + i) * kShadeChannels);
                            }
                          }
                        });
    }
    return;
  }
  std::vector<float> m(map_.width);
  for (int r = begin; r < end; ++r) colour_row(r, m.data(), out + size_t(r - begin) * out_row);
}

void ShadeRows::colour_row(int r, float* m, float* out) const {
  source_->row(r, m);
  shade_row(m, column_.data(), map_.width, map_.y + r, out);
}

void ShadeRows::values(int begin, int end, float* out) const {
  if (!has_values()) {
    std::fill_n(out, size_t(end - begin) * map_.width, 0.0f);
    return;
  }
  std::vector<float> m(map_.width);
  for (int r = begin; r < end; ++r) {
    source_->row(r, m.data());
    value_row(m.data(), column_.data(), map_.width, map_.y + r,
              out + size_t(r - begin) * map_.width);
  }
}

void ShadeRows::tile_values(int variant, int ty, float* out) const {
  if (!has_values()) {
    std::fill_n(out, tile_width_, 0.0f);
    return;
  }
  value_row(variants_[variant].row(ty), tile_column_.data(), tile_width_, ty, out);
}

std::span<const float> ShadeRows::cell_tiles() const {
  if (edges_apart_) return {};
  return shaded_tiles_;
}

Image render_shade(std::span<const Plane> variants, const MapOptions& map,
                   const ShadeOptions& shade) {
  const ShadeRows rows(variants, map, shade);
  Image image(map.width, map.height, kShadeChannels);
  parallel_for(map.height, 32,
               [&](int begin, int end) { rows.rows(begin, end, image.row(begin)); });
  return image;
}

}  // namespace blendtile
