#include "frontend/parse_values.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace boxwood {

namespace {

[[noreturn]] void bad(const std::string& flag, const std::string& v, const std::string& want) {
  throw std::invalid_argument(flag + ": '" + v + "' is not " + want);
}

std::vector<std::string> split(const std::string& v, char sep) {
  std::vector<std::string> out;
  size_t i = 0;
  for (;;) {
    size_t j = v.find(sep, i);
    out.push_back(v.substr(i, j == std::string::npos ? std::string::npos : j - i));
    if (j == std::string::npos) return out;
    i = j + 1;
  }
}

bool to_int(const std::string& s, int* out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return !s.empty() && ec == std::errc() && p == s.data() + s.size();
}

}  // namespace

double parse_number(const std::string& flag, const std::string& v) {
  double x = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || ec != std::errc() || p != v.data() + v.size() || !std::isfinite(x))
    bad(flag, v, "a finite number");
  return x;
}

Size2 parse_size(const std::string& flag, const std::string& v) {
  auto parts = split(v, 'x');
  Size2 s;
  if (parts.size() != 2 || !to_int(parts[0], &s.w) || !to_int(parts[1], &s.h))
    bad(flag, v, "WIDTHxHEIGHT");
  if (s.w < 1 || s.h < 1 || s.w > 32768 || s.h > 32768)
    bad(flag, v, "a size from 1x1 to 32768x32768");
  return s;
}

Vec3 parse_vec3(const std::string& flag, const std::string& v) {
  auto parts = split(v, ',');
  if (parts.size() != 3) bad(flag, v, "X,Y,Z");
  return {parse_number(flag, parts[0]), parse_number(flag, parts[1]),
          parse_number(flag, parts[2])};
}

Shard parse_shard(const std::string& flag, const std::string& v) {
  auto parts = split(v, '/');
  Shard s;
  if (parts.size() != 2 || !to_int(parts[0], &s.index) || !to_int(parts[1], &s.count) ||
      s.count < 1 || s.index < 0 || s.index >= s.count)
    bad(flag, v, "I/N with 0 <= I < N");
  return s;
}

}  // namespace boxwood
