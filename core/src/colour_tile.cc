// Colour tiles (docs/design.md §2.9): each channel through the one-channel pipeline, then one
// normalization for the channels together where a shared one keeps the hue.
#include <algorithm>

#include "blendtile/metrics.h"
#include "blendtile/normalize.h"
#include "blendtile/texture.h"
#include "tile_steps.h"

namespace blendtile::detail {
namespace {

// `range`: one affine map over every sample of every channel (alpha too), so the ratios of the
// colour channels' differences, the hue, stay as they were. `histogram`: each channel matched to
// its own source's values.
void normalize_colour(std::vector<std::vector<Plane>>& channels, Normalize mode,
                      const std::vector<Plane>& sources) {
  if (mode == Normalize::kHistogram) {
    for (size_t c = 0; c < channels.size(); ++c) {
      normalize_shared(channels[c], Normalize::kHistogram, sources[c]);
    }
    return;
  }
  std::vector<Plane> all;
  for (auto& planes : channels) {
    for (Plane& p : planes) all.push_back(std::move(p));
  }
  normalize_shared(all, mode, Plane());
  size_t i = 0;
  for (auto& planes : channels) {
    for (Plane& p : planes) p = std::move(all[i++]);
  }
}

// Rec. 709 luma of planes r, g, b, as extract_channel computes it.
Plane luma_of(const Plane& r, const Plane& g, const Plane& b) {
  Plane out(r.width(), r.height());
  for (size_t i = 0; i < out.size(); ++i) {
    out.data()[i] = 0.2126f * r.data()[i] + 0.7152f * g.data()[i] + 0.0722f * b.data()[i];
  }
  return out;
}

}  // namespace

Result<TileSet> make_colour_tiles(const TileRecipe& r, std::vector<Plane> planes) {
  TileSet set;
  for (Plane& full : planes) {
    BLENDTILE_ASSIGN_OR_RETURN(ChannelTiles made, channel_tiles(r, &full));
    full = Plane();  // freed as soon as its channel is made
    set.colour_sources.push_back(std::move(made.source));
    set.colour_variants.push_back(std::move(made.variants));
  }
  normalize_colour(set.colour_variants, r.normalize, set.colour_sources);

  const auto& v = set.colour_variants;
  const auto& s = set.colour_sources;
  for (size_t k = 0; k < v[0].size(); ++k)
    set.variants.push_back(luma_of(v[0][k], v[1][k], v[2][k]));
  set.source = luma_of(s[0], s[1], s[2]);

  return set;
}

TileMetrics colour_tile_metrics(const TileSet& set) {
  // A flat channel (the alpha of an opaque image) has no correlation to speak of: it is left out
  // of the smallest, which is 0 only when every channel is flat.
  const auto& v = set.colour_variants;
  const auto& s = set.colour_sources;
  TileMetrics m;
  bool any_correlation = false;
  for (size_t c = 0; c < v.size(); ++c) {
    m.seam_score_source = std::max(m.seam_score_source, seam_score(s[c]));
    m.seam_score = std::max(m.seam_score, seam_score(v[c][0]));
    const auto [lo, hi] = std::minmax_element(s[c].samples().begin(), s[c].samples().end());
    if (*lo == *hi) continue;
    const double r = pearson_correlation(v[c][0], s[c]);
    m.source_correlation = any_correlation ? std::min(m.source_correlation, r) : r;
    any_correlation = true;
  }
  return m;
}

}  // namespace blendtile::detail
