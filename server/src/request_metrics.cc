#include "blendtile/server/request_metrics.h"

#include <sstream>

namespace blendtile::server {

void RequestMetrics::observe(const std::string& route, int status, double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, status}];
  Histogram& h = latency_[route];
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];
  }
  ++h.count;
  h.sum += seconds;
}

std::string RequestMetrics::render() const {
  std::lock_guard lock(mutex_);
  std::ostringstream out;
  out << "# HELP blendtile_http_requests_total HTTP requests answered, by route and status.\n"
      << "# TYPE blendtile_http_requests_total counter\n";
  for (const auto& [key, n] : requests_) {
    out << "blendtile_http_requests_total{route=\"" << key.first << "\",status=\"" << key.second
        << "\"} " << n << "\n";
  }
  out << "# HELP blendtile_http_request_duration_seconds Time from request to response, by route.\n"
      << "# TYPE blendtile_http_request_duration_seconds histogram\n";
  for (const auto& [route, h] : latency_) {
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      out << "blendtile_http_request_duration_seconds_bucket{route=\"" << route << "\",le=\""
          << kBuckets[i] << "\"} " << h.counts[i] << "\n";
    }
    out << "blendtile_http_request_duration_seconds_bucket{route=\"" << route << "\",le=\"+Inf\"} "
        << h.count << "\n"
        << "blendtile_http_request_duration_seconds_sum{route=\"" << route << "\"} " << h.sum
        << "\n"
        << "blendtile_http_request_duration_seconds_count{route=\"" << route << "\"} " << h.count
        << "\n";
  }
  return out.str();
}

}  // namespace blendtile::server
