// The viewer's own files (server/viewer), compiled into the binary.
#pragma once
#include <string_view>
#include <vector>

namespace boxwood {

struct Asset {
  std::string_view name;  // "index.html", "viewer.js", ...
  std::string_view text;
};

const std::vector<Asset>& viewer_assets();

}  // namespace boxwood
