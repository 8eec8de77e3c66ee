#include "blendtile/seamless_layer.h"

namespace blendtile {

Image tile_image(const TileSet& set, int variant) {
  const int channels = set.channels();
  const Plane& first = set.variants_of(0)[variant];
  Image out(first.width(), first.height(), channels);
  for (int c = 0; c < channels; ++c) {
    const Plane& p = set.variants_of(c)[variant];
    for (int y = 0; y < p.height(); ++y) {
      const float* in = p.row(y);
      float* o = out.row(y) + c;
      for (int x = 0; x < p.width(); ++x) o[static_cast<size_t>(x) * channels] = in[x];
    }
  }
  return out;
}

TileRecipe seamless_layer_recipe(const Image& image) {
  TileRecipe r;
  r.source = SourceKind::kTexture;
  r.channel = image.channels() == 2 || image.channels() == 4 ? Channel::kRgba : Channel::kRgb;
  r.fit = Fit::kCrop;
  r.width = image.width() - image.width() % 2;
  r.height = image.height() - image.height() % 2;
  r.periodize = true;
  r.levels = 0;
  r.normalize = Normalize::kNone;
  r.variants = 1;
  r.border = default_border(r.width, r.height);
  return r;
}

Result<Image> seamless_layer(const Image& image) {
  if (image.width() < 2 || image.height() < 2) {
    return Status::InvalidArgument("texture", "a seamless layer needs at least 2x2 pixels");
  }
  BLENDTILE_ASSIGN_OR_RETURN(TileSet set, make_tiles(seamless_layer_recipe(image), &image));
  return tile_image(set, 0);
}

}  // namespace blendtile
