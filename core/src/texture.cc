#include "blendtile/texture.h"

#include <algorithm>
#include <string>

#include "oiio_backend.h"

namespace blendtile {

Result<Plane> extract_channel(const Image& image, Channel channel) {
  const int c = image.channels();
  const bool gray = c < 3;
  const bool has_alpha = c == 2 || c == 4;
  if (channel == Channel::kA && !has_alpha) {
    return Status::InvalidArgument("channel", "the texture has no alpha channel");
  }
  Plane out(image.width(), image.height());
  for (int y = 0; y < image.height(); ++y) {
    const float* in = image.row(y);
    float* o = out.row(y);
    for (int x = 0; x < image.width(); ++x, in += c) {
      switch (channel) {
        case Channel::kLuma:
          o[x] = gray ? in[0] : 0.2126f * in[0] + 0.7152f * in[1] + 0.0722f * in[2];
          break;
        case Channel::kR:
          o[x] = in[0];
          break;
        case Channel::kG:
          o[x] = gray ? in[0] : in[1];
          break;
        case Channel::kB:
          o[x] = gray ? in[0] : in[2];
          break;
        case Channel::kA:
          o[x] = in[c - 1];
          break;
      }
    }
  }
  return out;
}

Plane crop(const Plane& plane, int x0, int y0, int width, int height) {
  Plane out(width, height);
  for (int y = 0; y < height; ++y) std::copy_n(plane.row(y0 + y) + x0, width, out.row(y));
  return out;
}

Result<Plane> fit_to_size(const Plane& plane, int width, int height, Fit fit) {
  if (plane.width() == width && plane.height() == height) return plane;
  if (fit == Fit::kCrop) {
    if (plane.width() < width || plane.height() < height) {
      return Status::InvalidArgument(
          "fit", "the texture is " + std::to_string(plane.width()) + "x" +
                     std::to_string(plane.height()) + ", smaller than the tile's " +
                     std::to_string(width) + "x" + std::to_string(height) +
                     "; use fit 'resize' or a smaller size");
    }
    return crop(plane, (plane.width() - width) / 2, (plane.height() - height) / 2, width, height);
  }
  // Resampling is OpenImageIO's (one thread: it must not depend on the machine's thread count).
  Result<const OiioBackend*> oiio = oiio_backend();
  if (!oiio.ok()) {
    return Status::Unsupported("this build has no resampler for fit 'resize': it is PNG only (" +
                                   oiio.status().message() + "); use fit 'crop'",
                               "fit");
  }
  return (*oiio)->resize(plane, width, height);
}

}  // namespace blendtile
