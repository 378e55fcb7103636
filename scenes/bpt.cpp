#include "scenes/bpt.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "scenes/scene_json.h"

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
  if (count < 1 || count > 1e7 || count != std::floor(count))
    r.fail("the number of patches must be a whole number from 1 to 10^7");
  std::vector<BezierPatch> patches(static_cast<size_t>(count));
  for (BezierPatch& b : patches) {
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the patch file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_bpt(ss.str(), path);
}

}  // namespace boxwood
