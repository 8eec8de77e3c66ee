// Functions of the map (the paper's Fig. 5, docs/design.md §2.11): a colour image computed per
// pixel from a blend map (map.h) and the pixel's plane coordinates. marble, wood and clouds turn
// the map value M into a value v in [0, 1] and colour it through a ramp; ramp colours M itself;
// normal reads the map as a height field. Every function of X uses it modulo the tile width W (Y
// modulo H), so a shaded map keeps the tile's period exactly, and normal takes its differences on
// the plane (a window's edge pixels read their real neighbours), so pieces at offsets join
// exactly. Thread-safe. Rules: ShadeRows takes options that passed validate() and never fails.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "blendtile/map.h"
#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

enum class ShadeFunction { kRamp, kMarble, kWood, kClouds, kNormal };

// "ramp", "marble", "wood", "clouds", "normal", and back (false if unknown).
const char* shade_function_name(ShadeFunction function);
bool shade_function_from_name(std::string_view name, ShadeFunction* function);

// A colour stop: at value `pos` the colour `rgb` (each in [0, 1], as stored in an 8-bit image's
// /255); linear in between, the end colours beyond the ends.
struct ColorStop {
  double pos = 0;
  std::array<float, 3> rgb{};
  bool operator==(const ColorStop&) const = default;
};

inline constexpr int kMaxColorStops = 32;

// "pos:rrggbb,pos:rrggbb,…": 1 … kMaxColorStops stops, positions in [0, 1] and non-decreasing
// (two at one position make a hard edge). kInvalidArgument naming "stops" otherwise.
Result<std::vector<ColorStop>> parse_stops(std::string_view text);
// The canonical text of stops: positions in their shortest form, colours as lowercase hex.
std::string stops_text(std::span<const ColorStop> stops);

enum class NormalConvention {
  kOpenGl,   // green is +Y up the image
  kDirectX,  // green is +Y down the image
};

inline constexpr int kMinShadeFrequency = 1;
inline constexpr int kMaxShadeFrequency = 256;
inline constexpr double kMaxShadeStrength = 1000;

struct ShadeOptions {
  ShadeFunction function = ShadeFunction::kRamp;
  // The colour ramp of ramp, marble, wood and clouds; empty for the function's default.
  std::vector<ColorStop> stops;
  // marble: veins across the tile; wood: rings from a tile corner to the tile's centre.
  int frequency = 0;  // 0 for the function's default
  // marble, wood: turbulence, k · M added to the phase (in veins or rings); normal: the height of
  // map value 1, in pixels. Negative for the function's default.
  double strength = -1;
  double cover = 0.5;     // clouds: 0 clear sky … 1 overcast (the threshold is 1 − cover)
  double softness = 0.5;  // clouds: width of the soft threshold, 0 hard … 1
  NormalConvention convention = NormalConvention::kOpenGl;
};

// The defaults: ramp 0:000000,1:ffffff (the map itself); marble frequency 4, strength 1;
// wood frequency 8, strength 0.5; normal strength 4; and the colour ramps below.
int default_shade_frequency(ShadeFunction function);
double default_shade_strength(ShadeFunction function);
std::vector<ColorStop> default_stops(ShadeFunction function);

// The options with every default filled in (frequency, strength and stops of the function).
ShadeOptions resolved(const ShadeOptions& options);

// Whether option `name` ("stops", "frequency", "strength", "cover", "softness", "convention")
// applies to `function`: stops to all but normal, frequency to marble and wood, strength to
// marble, wood and normal, cover and softness to clouds, convention to normal. Callers refuse the
// others rather than ignore them.
bool shade_option_applies(ShadeFunction function, std::string_view name);

// Ok, or the first offending field ("stops", "frequency", "strength", "cover", "softness") named.
Status validate(const ShadeOptions& options);

// The colour of v through `stops` (v clamped to [0, 1]).
std::array<float, 3> ramp_color(std::span<const ColorStop> stops, float v);

inline constexpr int kShadeChannels = 3;

// The colour ramp, marble, wood and clouds give a pixel of value u (ShadeRows::values): a table
// of the function's colours at kLutSteps + 1 values of u, linear between them (exact where the
// colour is linear in u, as a ramp between stops is; within (2π/kLutSteps)²/8 of marble's sine).
// Normal has none (its table is the grey ramp's, unused). Thread-safe.
class ShadeColours {
 public:
  explicit ShadeColours(const ShadeOptions& options);
  std::array<float, 3> of(float u) const;
  // of(u) into out[0, 3), u in [0, 1].
  void put(float u, float* out) const {
    const float p = u * kLutSteps;
    const int j = std::min(static_cast<int>(p), kLutSteps - 1);
    const float t = p - static_cast<float>(j);
    const float* c = lut_.data() + 3 * j;
    for (int k = 0; k < 3; ++k) out[k] = c[k] + (c[k + 3] - c[k]) * t;
  }

 private:
  static constexpr int kLutSteps = 4096;
  std::vector<float> lut_;  // (kLutSteps + 1) × 3: the colour of u = i / kLutSteps
};

// A cells map of a tile set of at most this many samples (W × H × variants), and no more than the
// window's pixels, is shaded once per variant and its rows copied (the same floats as shading
// each pixel; 12 bytes a sample, 12 MiB at most); normals at the cells' edges are computed from
// their real neighbours unless the variants share their edge rows and columns (make_tiles'
// variants share their border band), where those are the shaded variants' own. A larger tile set
// and a stochastic map are shaded pixel by pixel.
inline constexpr int64_t kMaxShadedTileSamples = int64_t{1} << 20;

// Whether a map is shaded from its variants' tiles, once each, rather than pixel by pixel: a cells
// map whose window has at least as many pixels as the tile set (W × H × variants); a small window
// of a large tile is not. The rule of ShadeRows' shaded variants and of the indexed PNG's cells.
inline bool shades_from_tiles(const MapOptions& map, int64_t tile_set_pixels) {
  return map.arrangement == Arrangement::kCells &&
         tile_set_pixels <= int64_t{map.width} * map.height;
}

// The shaded map of `variants` that `map` describes, rows at a time: options as resolved() gives
// them. rows() is const and may run on many threads at once; `variants` must outlive the object.
class ShadeRows {
 public:
  ShadeRows(std::span<const Plane> variants, const MapOptions& map, const ShadeOptions& shade,
            std::shared_ptr<const GaussianTiles> gaussian = nullptr,
            int64_t max_shaded_tile_samples = kMaxShadedTileSamples);
  ~ShadeRows();
  const MapOptions& map() const { return map_; }
  // Rows [begin, end) of the image: (end − begin) × map.width × 3 floats.
  void rows(int begin, int end, float* out) const;
  // The same rows one at a time, for a caller that stores each at once: put(r, row) for r = begin
  // … end − 1 in order, `row` map.width × 3 floats valid until put returns (one row's buffer,
  // which stays in cache where a range's rows would not: 768 KiB for 16 rows 4096 wide).
  using RowPut = std::function<void(int r, const float* row)>;
  void rows(int begin, int end, const RowPut& put) const;
  // The same rows at 8 bits, each sample quantize_u8 (quantize.h) of its float: row r's
  // map.width × 3 bytes written at at(r), for r = begin … end − 1 in order. A stochastic normal
  // map's are computed straight in bytes, eight pixels at a time where the processor has AVX,
  // with no floats stored between; the others are quantized from rows(put)'s.
  using RowBytesAt = std::function<uint8_t*(int r)>;
  void rows_u8(int begin, int end, const RowBytesAt& at) const;
  // When every row is a cells map of the shaded variants (nothing at the cells' edges computed
  // apart), those variants, W × H × 3 floats each, one after the other; else empty. The PNG
  // encoder copies their samples as the map's does.
  std::span<const float> cell_tiles() const;
  int tile_width() const { return tile_width_; }
  int tile_height() const { return tile_height_; }
  int variant_count() const { return static_cast<int>(variants_.size()); }

  // ramp, marble, wood and clouds colour each pixel as colour_of(u) of a value u in [0, 1]: the
  // map value for ramp and clouds, marble's phase and wood's ring (in turns). normal has none.
  bool has_values() const { return shade_.function != ShadeFunction::kNormal; }
  // Rows [begin, end) of u, (end − begin) × map.width floats; zeros where !has_values().
  void values(int begin, int end, float* out) const;
  // Row ty of variant `variant`'s u as a cell shows it (tile_width floats): a cells map's u is
  // its cells' rows of these, as its colours are cell_tiles()'; zeros where !has_values().
  void tile_values(int variant, int ty, float* out) const;
  // The colours of the values.
  const ShadeColours& colours() const { return colours_; }

  // Which path computes a stochastic map's normals: one pixel at a time, SSE's four, or the
  // fastest the processor has (the default: AVX's eight where it is there). All give the same
  // floats (tests compare them).
  enum class NormalPath { kPlain, kFourWide, kFastest };
  void set_normal_path(NormalPath path) { normal_path_ = path; }

 private:
  float column_of(int64_t tile_x) const;
  void value_row(const float* m, const float* column, int width, int64_t y, float* u) const;
  void shade_row(const float* m, const float* column, int width, int64_t y, float* out) const;
  // Row r of a colour function shaded pixel by pixel, its map row rendered into m (map.width).
  void colour_row(int r, float* m, float* out) const;
  void normal_row(const float* above, const float* m, const float* below, int width,
                  float* out) const;
  void normal_row_u8(const float* above, const float* m, const float* below, int width,
                     uint8_t* out) const;
  void normal_at(int64_t x, int64_t y, float* out) const;

  std::span<const Plane> variants_;
  MapOptions map_;
  ShadeOptions shade_;
  ShadeColours colours_;
  int tile_width_, tile_height_;
  // The map rows rendered: the window itself, or for normal one pixel more on every side.
  std::unique_ptr<MapRows> source_;
  std::vector<float> column_;       // per column: marble's f X/W (in turns), wood's sin²(πX/W)
  std::vector<float> tile_column_;  // the same, of the tile's columns
  void allocate_shaded_tiles(size_t floats);
  // Cells: each variant shaded, W × H × 3 each (empty if not), in shaded_storage_.
  std::unique_ptr<float[]> shaded_storage_;
  std::span<float> shaded_tiles_;
  // Normal: whether the cells' edge pixels need their neighbours read across the edge (the
  // variants differ on their edge rows or columns).
  bool edges_apart_ = false;
  NormalPath normal_path_ = NormalPath::kFastest;
};

// The whole shaded image (3 channels), rows in parallel: the same samples for any thread count.
Image render_shade(std::span<const Plane> variants, const MapOptions& map,
                   const ShadeOptions& shade);

}  // namespace blendtile
