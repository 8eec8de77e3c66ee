// Plane: a W×H grid of float32 samples, row-major, and Image: W×H pixels of C interleaved float32
// channels. All tile math runs on Planes; textures and blends are Images. Values, not handles:
// copying copies the samples. Not synchronized: share const references between threads only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "blendtile/periodic.h"

namespace blendtile {

class Plane {
 public:
  Plane() = default;
  Plane(int width, int height, float fill = 0.0f)
      : width_(width), height_(height), data_(static_cast<size_t>(width) * height, fill) {}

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
  std::vector<float>& samples() { return data_; }
  const std::vector<float>& samples() const { return data_; }

  bool operator==(const Plane& other) const = default;

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<float> data_;
};

class Image {
 public:
  Image() = default;
  Image(int width, int height, int channels, float fill = 0.0f)
      : width_(width),
        height_(height),
        channels_(channels),
        data_(static_cast<size_t>(width) * height * channels, fill) {}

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
  std::vector<float> data_;
};

}  // namespace blendtile
