// Prometheus text exposition (format 0.0.4): the service's own counters, and
// a writer the /metrics route uses to add gauges read from elsewhere.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <utility>

namespace boxwood {

// Writes families and samples. Label values must come from a fixed set
// (route names, scene names checked at start-up), never from a request.
class PromWriter {
 public:
  void family(const std::string& name, const char* type, const char* help);
  void sample(const std::string& name, double value, const std::string& labels = "");
  const std::string& text() const { return out_; }

 private:
  std::string out_;
};

// `name="value"`, escaping \, " and newlines as the format asks.
std::string prom_label(const std::string& name, const std::string& value);

class Metrics {
 public:
  // One answered request: its route (a fixed name) and status.
  void count_request(const char* route, int status);
  // The time one render took, encoding included.
  void observe_render(double seconds);

  void write(PromWriter& w) const;

  static constexpr std::array<double, 12> kBuckets{0.005, 0.01, 0.025, 0.05, 0.1, 0.25,
                                                   0.5,   1,    2.5,   5,    10,  30};

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, int>, uint64_t> requests_;
  std::array<uint64_t, kBuckets.size()> buckets_{};  // not cumulative here
  uint64_t renders_ = 0;
  double render_seconds_ = 0;
};

}  // namespace boxwood
