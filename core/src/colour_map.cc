#include "blendtile/colour_map.h"

#include <cmath>
#include <string>

namespace blendtile {
namespace {

// Cyclic Jacobi rotations of the symmetric 3 × 3 matrix a until it is diagonal: its diagonal
// then holds the eigenvalues, and column j of v the eigenvector of a[j][j].
void jacobi_eigen(double a[3][3], double v[3][3]) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) v[i][j] = i == j ? 1.0 : 0.0;
  }
  constexpr int kPairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int sweep = 0; sweep < 64; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off == 0.0 || off <= 1e-30 * diag) break;
    for (const auto& pq : kPairs) {
      const int p = pq[0], q = pq[1];
      if (a[p][q] == 0.0) continue;
      const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
      const double t =
          (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
      const double c = 1.0 / std::sqrt(t * t + 1.0);
      const double s = t * c;
      for (int k = 0; k < 3; ++k) {  // a ← a · J
        const double kp = a[k][p], kq = a[k][q];
        a[k][p] = c * kp - s * kq;
        a[k][q] = s * kp + c * kq;
      }
      for (int k = 0; k < 3; ++k) {  // a ← Jᵀ · a
        const double pk = a[p][k], qk = a[q][k];
        a[p][k] = c * pk - s * qk;
        a[q][k] = s * pk + c * qk;
      }
      for (int k = 0; k < 3; ++k) {  // v ← v · J
        const double kp = v[k][p], kq = v[k][q];
        v[k][p] = c * kp - s * kq;
        v[k][q] = s * kp + c * kq;
      }
    }
  }
}

}  // namespace

ColourAxes colour_axes(const std::vector<Plane>& r, const std::vector<Plane>& g,
                       const std::vector<Plane>& b) {
  const std::vector<Plane>* ch[3] = {&r, &g, &b};
  ColourAxes out;
  double n = 0;
  for (int c = 0; c < 3; ++c) {
    double sum = 0;
    for (const Plane& p : *ch[c]) {
      for (float v : p.samples()) sum += v;
    }
    if (c == 0) {
      for (const Plane& p : r) n += static_cast<double>(p.size());
    }
    out.mean[c] = n > 0 ? sum / n : 0.0;
  }
  double cov[3][3] = {};
  for (size_t k = 0; k < r.size(); ++k) {
    const float* pc[3] = {r[k].data(), g[k].data(), b[k].data()};
    for (size_t i = 0; i < r[k].size(); ++i) {
      const double d[3] = {pc[0][i] - out.mean[0], pc[1][i] - out.mean[1], pc[2][i] - out.mean[2]};
      for (int x = 0; x < 3; ++x) {
        for (int y = x; y < 3; ++y) cov[x][y] += d[x] * d[y];
      }
    }
  }
  for (int x = 0; x < 3; ++x) {
    for (int y = x; y < 3; ++y) {
      cov[x][y] = n > 0 ? cov[x][y] / n : 0.0;
      cov[y][x] = cov[x][y];
    }
  }
  double vec[3][3];
  jacobi_eigen(cov, vec);
  int order[3] = {0, 1, 2};  // by decreasing eigenvalue; a stable sort of three
  for (int i = 1; i < 3; ++i) {
    for (int j = i; j > 0 && cov[order[j]][order[j]] > cov[order[j - 1]][order[j - 1]]; --j) {
      std::swap(order[j], order[j - 1]);
    }
  }
  for (int j = 0; j < 3; ++j) {
    const int e = order[j];
    out.variance[j] = cov[e][e];
    int largest = 0;
    for (int c = 1; c < 3; ++c) {
      if (std::abs(vec[c][e]) > std::abs(vec[largest][e])) largest = c;
    }
    const double sign = vec[largest][e] < 0 ? -1.0 : 1.0;
    for (int c = 0; c < 3; ++c) out.axis[j][c] = sign * vec[c][e];
  }
  return out;
}

Status check_colour_stochastic_tiles(int tile_width, int tile_height, int variants, int channels) {
  const int64_t samples = int64_t{tile_width} * tile_height * variants * channels;
  if (samples <= kMaxStochasticSamples) return Status::Ok();
  return Status::InvalidArgument(
      "arrangement",
      "stochastic maps take tile sets of at most 2^24 samples (width x height x variants x "
      "channels); this one has " +
          std::to_string(samples));
}

ColourMapRows::ColourMapRows(const TileSet& tiles, const MapOptions& options)
    : options_(options), channels_(tiles.channels()) {
  const auto& v = tiles.colour_variants;
  if (options.arrangement == Arrangement::kCells) {
    for (int c = 0; c < channels_; ++c) planes_.push_back(std::make_unique<MapRows>(v[c], options));
    return;
  }
  axes_ = colour_axes(v[0], v[1], v[2]);
  axis_planes_.resize(3);
  for (int j = 0; j < 3; ++j) {
    const double* e = axes_.axis[j];
    for (size_t k = 0; k < v[0].size(); ++k) {
      Plane p(v[0][k].width(), v[0][k].height());
      const float *r = v[0][k].data(), *g = v[1][k].data(), *b = v[2][k].data();
      for (size_t i = 0; i < p.size(); ++i) {
        p.data()[i] =
            static_cast<float>(e[0] * (r[i] - axes_.mean[0]) + e[1] * (g[i] - axes_.mean[1]) +
                               e[2] * (b[i] - axes_.mean[2]));
      }
      axis_planes_[j].push_back(std::move(p));
    }
  }
  for (int j = 0; j < 3; ++j)
    planes_.push_back(std::make_unique<MapRows>(axis_planes_[j], options));
  if (channels_ == 4) planes_.push_back(std::make_unique<MapRows>(v[3], options));
}

ColourMapRows::~ColourMapRows() = default;

void ColourMapRows::row(int row, float* out) const {
  const int w = options_.width;
  std::vector<float> planar(static_cast<size_t>(w) * planes_.size());
  for (size_t p = 0; p < planes_.size(); ++p) planes_[p]->row(row, planar.data() + p * w);
  const int c_count = channels_;
  if (options_.arrangement == Arrangement::kCells) {
    for (int c = 0; c < c_count; ++c) {
      for (int x = 0; x < w; ++x) out[static_cast<size_t>(x) * c_count + c] = planar[c * w + x];
    }
    return;
  }
  const double(*e)[3] = axes_.axis;
  for (int x = 0; x < w; ++x) {
    const double a0 = planar[x], a1 = planar[w + x], a2 = planar[2 * w + x];
    float* px = out + static_cast<size_t>(x) * c_count;
    for (int c = 0; c < 3; ++c) {
      px[c] = static_cast<float>(axes_.mean[c] + e[0][c] * a0 + e[1][c] * a1 + e[2][c] * a2);
    }
    if (c_count == 4) px[3] = planar[3 * w + x];
  }
}

}  // namespace blendtile
