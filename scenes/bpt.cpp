#include "scenes/bpt.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "base/read_file.h"
#include "scenes/scene_json.h"
#include "scenes/scene_limits.h"

namespace boxwood {

namespace {

// Reads whitespace-separated numbers line by line, knowing where it is.
class LineReader {
 public:
  LineReader(const std::string& text, const std::string& origin) : in_(text), origin_(origin) {}

  // The next non-empty line's numbers; `want` of them exactly.
  std::vector<double> numbers(size_t want, const char* what) {
    std::string line;
    do {
      if (!std::getline(in_, line)) {
        ++line_no_;  // the line that is missing
        fail("unexpected end of file, expected " + std::string(what));
      }
      ++line_no_;
    } while (line.find_first_not_of(" \t\r") == std::string::npos);
    std::vector<double> out;
    std::istringstream words(line);
    std::string w;
    while (words >> w) {
      double v = 0;
      auto [p, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
      if (ec != std::errc() || p != w.data() + w.size())
        fail("'" + w + "' is not a number (expected " + what + ")");
      if (!std::isfinite(v)) fail("'" + w + "' is not a finite number");
      out.push_back(v);
    }
    if (out.size() != want)
      fail("expected " + std::string(what) + " (" + std::to_string(want) + " numbers), found " +
           std::to_string(out.size()));
    return out;
  }

  void expect_end() {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_no_;
      if (line.find_first_not_of(" \t\r") != std::string::npos)
        fail("unexpected text after the last patch");
    }
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw SceneError(origin_ + ":" + std::to_string(line_no_) + ": " + what);
  }

 private:
  std::istringstream in_;
  std::string origin_;
  int line_no_ = 0;
};

}  // namespace

std::vector<BezierPatch> parse_bpt(const std::string& text, const std::string& origin) {
  LineReader r(text, origin);
  double count = r.numbers(1, "the number of patches")[0];
  if (count < 1 || count > limits::kPatches || count != std::floor(count))
    r.fail("the number of patches must be a whole number from 1 to " +
           std::to_string(limits::kPatches) + " (the limit; see Limits in scenes/README.md)");
  // Grown as patches are read, not sized by the count: a short file claiming
  // a million patches fails at its end without a large allocation first.
  std::vector<BezierPatch> patches;
  for (size_t i = 0; i < static_cast<size_t>(count); ++i) {
    BezierPatch& b = patches.emplace_back();
    auto deg = r.numbers(2, "the degrees \"3 3\"");
    if (deg[0] != 3 || deg[1] != 3) r.fail("only bicubic patches (\"3 3\") are supported");
    for (Vec3& p : b.p) {
      auto xyz = r.numbers(3, "a control point x y z");
      p = {xyz[0], xyz[1], xyz[2]};
    }
  }
  r.expect_end();
  return patches;
}

std::vector<BezierPatch> read_bpt_file(const std::string& path) {
  try {
    return parse_bpt(read_regular_file(path, limits::kImportFileBytes, "the patch file"), path);
  } catch (const SceneError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw SceneError(e.what());
  }
}

}  // namespace boxwood
