// Plane: a W×H grid of float32 samples, row-major, and Image: W×H pixels of C interleaved float32
// channels. All tile math runs on Planes; textures and blends are Images. Values, not handles:
// copying copies the samples. Not synchronized: share const references between threads only.
// Samples live in SampleAllocator's blocks (sample_allocator.h: huge pages for whole images).
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>

#include "blendtile/periodic.h"
#include "blendtile/sample_allocator.h"

namespace blendtile {

class Plane {
 public:
  Plane() = default;
  Plane(int width, int height, float fill = 0.0f)
      : width_(width), height_(height), data_(static_cast<size_t>(width) * height, fill) {}
  // A plane whose samples are not written yet: for a caller that writes every one of them
  // before any is read (no zero-fill of a buffer that is overwritten whole).
  static Plane uninitialized(int width, int height) {
    Plane p;
    p.width_ = width;
    p.height_ = height;
    p.data_ = Samples<float>(static_cast<size_t>(width) * height);
    return p;
  }
  // p's samples, in row order, as a width × height plane: a buffer passed on without a new one
  // (and its page faults). width × height must be p.size().
  static Plane reshaped(Plane&& p, int width, int height) {
    assert(static_cast<size_t>(width) * height == p.size());
    Plane out;
    out.width_ = width;
    out.height_ = height;
    out.data_ = std::move(p.data_);
    p.width_ = p.height_ = 0;
    return out;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  size_t size() const { return data_.size(); }
  bool empty() const { return data_.empty(); }

  float* row(int y) { return data_.data() + static_cast<size_t>(y) * width_; }
  const float* row(int y) const { return data_.data() + static_cast<size_t>(y) * width_; }
  float& at(int x, int y) { return row(y)[x]; }
  float at(int x, int y) const { return row(y)[x]; }
  // The sample at (x mod W, y mod H): the plane seen as one period of an infinite plane.
  float at_periodic(int64_t x, int64_t y) const {
    return at(periodic_index(x, width_), periodic_index(y, height_));
  }

  float* data() { return data_.data(); }
  const float* data() const { return data_.data(); }
  Samples<float>& samples() { return data_; }
  const Samples<float>& samples() const { return data_; }

  bool operator==(const Plane& other) const = default;

 private:
  int width_ = 0;
  int height_ = 0;
  Samples<float> data_;
};

class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels, float fill = 0.0f)
      : width_(width),
        height_(height),
        channels_(channels),
        data_(static_cast<size_t>(width) * height * channels, fill) {}
  // As Plane::uninitialized: every sample is the caller's to write before any is read.
  static Image uninitialized(int width, int height, int channels) {
    Image image;
    image.width_ = width;
    image.height_ = height;
    image.channels_ = channels;
    image.data_ = Samples<float>(static_cast<size_t>(width) * height * channels);
    return image;
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }
  bool empty() const { return data_.empty(); }

  float* pixel(int x, int y) {
    return data_.data() + (static_cast<size_t>(y) * width_ + x) * channels_;
  }
  const float* pixel(int x, int y) const {
    return data_.data() + (static_cast<size_t>(y) * width_ + x) * channels_;
  }
  float* row(int y) { return pixel(0, y); }
  const float* row(int y) const { return pixel(0, y); }
  float* data() { return data_.data(); }
  const float* data() const { return data_.data(); }

  bool operator==(const Image& other) const = default;

 private:
  int width_ = 0;
  int height_ = 0;
  int channels_ = 0;
  Samples<float> data_;
};

}  // namespace blendtile
