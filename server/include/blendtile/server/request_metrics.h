// Request counters and latency histograms by route and status, rendered in the Prometheus text
// format. Thread-safe.
#pragma once

#include <array>
#include <map>
#include <mutex>
#include <string>

namespace blendtile::server {

class RequestMetrics {
 public:
  // Upper bounds of the latency buckets, in seconds.
  static constexpr std::array<double, 13> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1,
                                                      0.25,  0.5,    1.0,   2.5,  5.0,   10.0};

  void observe(const std::string& route, int status, double seconds);

  // blendtile_http_requests_total and blendtile_http_request_duration_seconds.
  std::string render() const;

 private:
  struct Histogram {
    std::array<uint64_t, kBuckets.size()> counts{};
    uint64_t count = 0;
    double sum = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;
  std::map<std::string, Histogram> latency_;
};

}  // namespace blendtile::server
