// Turning an uploaded texture into a source tile (docs/design.md §2.4): pick one channel (or the
// colour channels, each a plane of its own), then fit it to the tile size by centre crop or resize.
// Values are those of the decoded image (codec.h scales integer formats to [0, 1]). Thread-safe.
#pragma once

#include <vector>

#include "blendtile/plane.h"
#include "blendtile/status.h"

namespace blendtile {

// kRgb and kRgba are colour: the tile is made of 3 or 4 planes, one per channel (tile.h).
enum class Channel { kLuma, kR, kG, kB, kA, kRgb, kRgba };

// 1 for one channel, 3 for kRgb, 4 for kRgba.
int channel_count(Channel channel);

enum class Fit {
  kCrop,    // the centre window of the tile's size; the texture must be at least that large
  kResize,  // resampled (stretched) to exactly the tile's size: resample.h's Catmull-Rom
};

// Ok, or extract_planes' failure for `channel` of an image of `channels` channels.
Status check_channel(int channels, Channel channel);
// Ok, or fit_to_size's crop failure for a texture_width × texture_height texture.
Status check_crop(int texture_width, int texture_height, int width, int height);

// Luma is Rec. 709 (0.2126 R + 0.7152 G + 0.0722 B), or the gray channel of a 1- or 2-channel
// image; r/g/b of a gray image are its gray channel. Fails when `a` is asked of an image without
// alpha (channels 1 or 3). `channel` must not be colour (see extract_planes).
Result<Plane> extract_channel(const Image& image, Channel channel);

// The planes of `channel`: the one extract_channel gives, or R, G, B (and A) for a colour channel,
// a gray image's gray standing for each of R, G and B. kRgba fails like kA without alpha.
Result<std::vector<Plane>> extract_planes(const Image& image, Channel channel);

// The width × height window of `plane` whose top-left pixel is (x0, y0); it must lie inside.
Plane crop(const Plane& plane, int x0, int y0, int width, int height);

// Fits `plane` to width × height. Crop fails (field "fit") when the plane is smaller.
Result<Plane> fit_to_size(const Plane& plane, int width, int height, Fit fit);

}  // namespace blendtile
