// The common .bpt text format of Bézier patches: the number of patches, then
// per patch a line "3 3" (the degrees in u and v) and 16 lines "x y z"
// (point k is P[k / 4][k % 4]).
#pragma once
#include <string>
#include <vector>

#include "core/bezier.h"

namespace boxwood {

// Throws SceneError naming `origin` and the line of the first problem.
std::vector<BezierPatch> parse_bpt(const std::string& text, const std::string& origin);
std::vector<BezierPatch> read_bpt_file(const std::string& path);

}  // namespace boxwood
