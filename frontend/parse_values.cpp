#include "frontend/parse_values.h"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "base/paths.h"

namespace boxwood {

namespace {

[[noreturn]] void bad(const std::string& flag, const std::string& v, const std::string& want) {
  throw std::invalid_argument(flag + ": '" + v + "' is not " + want);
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

uint64_t megabytes(const std::string& flag, double mb) {
  constexpr double kMaxMB = 1 << 30;  // 1 PB: beyond any machine, within uint64_t bytes
  if (!(mb >= 0 && mb <= kMaxMB))
    throw std::invalid_argument(flag + " must be a number of MB from 0 to " +
                                std::to_string(static_cast<uint64_t>(kMaxMB)));
  return static_cast<uint64_t>(mb * 1048576.0);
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
  return {parse_number(flag, parts[0]), parse_number(flag, parts[1]), parse_number(flag, parts[2])};
}

TileSubset parse_tile_subset(const std::string& flag, const std::string& v) {
  auto parts = split(v, '/');
  TileSubset s;
  if (parts.size() != 2 || !to_int(parts[0], &s.index) || !to_int(parts[1], &s.count) ||
      s.count < 1 || s.index < 0 || s.index >= s.count)
    bad(flag, v, "I/N with 0 <= I < N");
  return s;
}

}  // namespace boxwood
