// Parsers for the command line's compound values. Each throws
// std::invalid_argument with a message naming the flag.
#pragma once
#include <string>

#include "core/render.h"
#include "core/vec.h"

namespace boxwood {

struct Size2 {
  int w = 0, h = 0;
};

Size2 parse_size(const std::string& flag, const std::string& v);  // "WxH", 1..32768 each
Vec3 parse_vec3(const std::string& flag, const std::string& v);   // "X,Y,Z", finite
TileSubset parse_tile_subset(const std::string& flag, const std::string& v);  // "I/N", 0 <= I < N
double parse_number(const std::string& flag, const std::string& v);

// A budget given in MB (a cache's): finite, from 0 to 2^30 MB, in bytes.
uint64_t megabytes(const std::string& flag, double mb);

}  // namespace boxwood
