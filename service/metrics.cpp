#include "service/metrics.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace boxwood {

namespace {

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  // The shortest form that reads back as the same double.
  char buf[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

}  // namespace

std::string prom_label(const std::string& name, const std::string& value) {
  std::string out;
  out.reserve(name.size() + value.size() + 4);
  out.append(name).append("=\"");
  for (char c : value) {
    if (c == '\n') {
      out.append("\\n");
    } else {
      if (c == '\\' || c == '"') out.push_back('\\');
      out.push_back(c);
    }
  }
  out.push_back('"');
  return out;
}

void PromWriter::family(const std::string& name, const char* type, const char* help) {
  out_.append("# HELP ").append(name).append(" ").append(help).append("\n");
  out_.append("# TYPE ").append(name).append(" ").append(type).append("\n");
}

void PromWriter::sample(const std::string& name, double value, const std::string& labels) {
  out_.append(name);
  if (!labels.empty()) out_.append("{").append(labels).append("}");
  out_.append(" ").append(number(value)).append("\n");
}

void Metrics::count_request(const char* route, int status) {
  std::lock_guard lock(mutex_);
  requests_[{route, status}]++;
}

void Metrics::observe_render(double seconds) {
  std::lock_guard lock(mutex_);
  renders_++;
  render_seconds_ += seconds;
  for (size_t i = 0; i < kBuckets.size(); ++i)
    if (seconds <= kBuckets[i]) {
      buckets_[i]++;
      break;
    }
}

void Metrics::write(PromWriter& w) const {
  std::lock_guard lock(mutex_);
  w.family("boxwood_http_requests_total", "counter", "HTTP requests answered, by route and status");
  for (const auto& [key, n] : requests_)
    w.sample(
        "boxwood_http_requests_total", static_cast<double>(n),
        prom_label("route", key.first) + "," + prom_label("status", std::to_string(key.second)));
  w.family("boxwood_render_seconds", "histogram", "Time of one render, encoding included");
  uint64_t cumulative = 0;
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    cumulative += buckets_[i];
    w.sample("boxwood_render_seconds_bucket", static_cast<double>(cumulative),
             prom_label("le", number(kBuckets[i])));
  }
  w.sample("boxwood_render_seconds_bucket", static_cast<double>(renders_), "le=\"+Inf\"");
  w.sample("boxwood_render_seconds_sum", render_seconds_);
  w.sample("boxwood_render_seconds_count", static_cast<double>(renders_));
}

}  // namespace boxwood
