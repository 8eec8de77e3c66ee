// Maps of colour tiles (docs/design.md §2.9), either arrangement, as rows of interleaved channels.
// Cells: every channel shows the same cell's variant, each channel's map made as map.h makes one.
// Stochastic: the R, G, B samples decorrelated first (principal axes of their covariance), each
// axis Gaussianized, blended and mapped back through its own quantiles on its own, then rotated
// back; alpha is an axis of its own. Rules as map.h: options that passed validate(), a colour
// TileSet (TileSet::channels() 3 or 4) that outlives the object; row() is const, thread-safe, and
// the same samples for any thread count.
#pragma once

#include <memory>
#include <vector>

#include "blendtile/map.h"
#include "blendtile/status.h"
#include "blendtile/tile.h"

namespace blendtile {

// The principal axes of a set of colours: their mean, and the unit eigenvectors of their 3 × 3
// covariance, by decreasing eigenvalue, each with its largest-magnitude component positive (the
// first such on a tie), so that the same colours give the same axes on every run.
struct ColourAxes {
  double mean[3] = {0, 0, 0};
  double axis[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // axis[j][c]: channel c of axis j
  double variance[3] = {0, 0, 0};                         // the eigenvalues
};

// Of every sample of the planes r[k], g[k], b[k] together (one size each), in a fixed order.
ColourAxes colour_axes(const std::vector<Plane>& r, const std::vector<Plane>& g,
                       const std::vector<Plane>& b);

// A stochastic colour map Gaussianizes each of its channels' variants (K · W · H samples a
// channel): at most kMaxStochasticSamples in all. Ok, or kInvalidArgument naming "arrangement".
Status check_colour_stochastic_tiles(int tile_width, int tile_height, int variants, int channels);

class ColourMapRows {
 public:
  ColourMapRows(const TileSet& tiles, const MapOptions& options);
  ~ColourMapRows();
  int channels() const { return channels_; }
  const MapOptions& options() const { return options_; }
  // Writes row `row` (0 ≤ row < height): options.width × channels() floats, pixel after pixel.
  void row(int row, float* out) const;

 private:
  MapOptions options_;
  int channels_;
  ColourAxes axes_;
  std::vector<std::vector<Plane>> axis_planes_;   // stochastic: R, G, B projected on the axes
  std::vector<std::unique_ptr<MapRows>> planes_;  // per channel (cells) or per axis, then alpha
};

}  // namespace blendtile
