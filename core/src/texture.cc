#include "blendtile/texture.h"

#include <algorithm>
#include <string>

#include "blendtile/resample.h"

namespace blendtile {

int channel_count(Channel channel) {
  return channel == Channel::kRgb ? 3 : channel == Channel::kRgba ? 4 : 1;
}

Status check_channel(int channels, Channel channel) {
  const bool has_alpha = channels == 2 || channels == 4;
  if ((channel == Channel::kA || channel == Channel::kRgba) && !has_alpha) {
    return Status::InvalidArgument("channel", "the texture has no alpha channel");
  }
  return Status::Ok();
}

Status check_crop(int texture_width, int texture_height, int width, int height) {
  if (texture_width < width || texture_height < height) {
    return Status::InvalidArgument("fit", "the texture is " + std::to_string(texture_width) + "x" +
                                              std::to_string(texture_height) +
                                              ", smaller than the tile's " + std::to_string(width) +
                                              "x" + std::to_string(height) +
                                              "; use fit 'resize' or a smaller size");
  }
  return Status::Ok();
}

Result<Plane> extract_channel(const Image& image, Channel channel) {
  if (channel_count(channel) != 1) {
    return Status::InvalidArgument("channel", "a colour channel is several planes");
  }
  const int c = image.channels();
  const bool gray = c < 3;
  BLENDTILE_RETURN_IF_ERROR(check_channel(c, channel));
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
        case Channel::kRgb:
        case Channel::kRgba:
          break;
      }
    }
  }
  return out;
}

Result<std::vector<Plane>> extract_planes(const Image& image, Channel channel) {
  std::vector<Plane> planes;
  if (channel_count(channel) == 1) {
    BLENDTILE_ASSIGN_OR_RETURN(Plane p, extract_channel(image, channel));
    planes.push_back(std::move(p));
    return planes;
  }
  const Channel kOrder[] = {Channel::kR, Channel::kG, Channel::kB, Channel::kA};
  for (int c = 0; c < channel_count(channel); ++c) {
    BLENDTILE_ASSIGN_OR_RETURN(Plane p, extract_channel(image, kOrder[c]));
    planes.push_back(std::move(p));
  }
  return planes;
}

Plane crop(const Plane& plane, int x0, int y0, int width, int height) {
  Plane out = Plane::uninitialized(width, height);
  for (int y = 0; y < height; ++y) std::copy_n(plane.row(y0 + y) + x0, width, out.row(y));
  return out;
}

Result<Plane> fit_to_size(const Plane& plane, int width, int height, Fit fit) {
  if (plane.width() == width && plane.height() == height) return plane;
  if (fit == Fit::kCrop) {
    BLENDTILE_RETURN_IF_ERROR(check_crop(plane.width(), plane.height(), width, height));
    return crop(plane, (plane.width() - width) / 2, (plane.height() - height) / 2, width, height);
  }
  return resample(plane, width, height);
}

}  // namespace blendtile
