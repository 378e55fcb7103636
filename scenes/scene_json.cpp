#include "scenes/scene_json.h"

#include <vector>

#include "base/paths.h"
#include "base/read_file.h"
#include "scenes/scene_limits.h"
#include "scenes/scene_reader.h"

namespace boxwood {

namespace {

// Line and column (1-based) of a byte offset, for syntax errors.
std::string line_col(const std::string& text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

// Bounds the document's nesting and the entries of each object and array as
// the parser goes, before anything deep or large is built (or copied).
class JsonBounds {
 public:
  explicit JsonBounds(const std::string& origin) : origin_(origin) {}

  bool operator()(int, Json::parse_event_t event, Json&) {
    using E = Json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start:
        if (open_.size() >= static_cast<size_t>(limits::kJsonDepth))
          fail("JSON nested deeper than " + std::to_string(limits::kJsonDepth) + " levels");
        open_.push_back({event == E::array_start, 0});
        break;
      case E::object_end:
      case E::array_end:
        open_.pop_back();
        count_in_array();
        break;
      case E::key:
        count();
        break;
      case E::value:
        count_in_array();
        break;
    }
    return true;
  }

 private:
  struct Open {
    bool array;
    int entries;
  };
  void count_in_array() {
    if (!open_.empty() && open_.back().array) count();
  }
  void count() {
    const Open& o = open_.back();
    int limit = o.array ? limits::kJsonArrayEntries : limits::kJsonObjectKeys;
    if (++open_.back().entries > limit)
      fail(std::string(o.array ? "an array has more than " : "an object has more than ") +
           std::to_string(limit) + (o.array ? " entries" : " keys"));
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw SceneError(origin_ + ": " + what + " (the limit; see Limits in scenes/README.md)");
  }

  const std::string& origin_;
  std::vector<Open> open_;
};

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& origin,
                      const std::string& base_dir, GraphSink* sink) {
  Json doc;
  try {
    doc = Json::parse(text, JsonBounds(origin));
  } catch (const Json::parse_error& e) {
    std::string msg = e.what();
    // nlohmann's message starts with its own prefix; keep only the reason.
    if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
    throw SceneError(origin + ":" + line_col(text, e.byte == 0 ? 0 : e.byte - 1) +
                     ": malformed JSON: " + msg);
  } catch (const Json::out_of_range& e) {
    // A number too large for a double (1e999). nlohmann names the literal but
    // not where it is: find its first occurrence for the line and column.
    std::string msg = e.what();
    size_t q0 = msg.find('\''), q1 = msg.rfind('\'');
    size_t at = q0 < q1 ? text.find(msg.substr(q0 + 1, q1 - q0 - 1)) : std::string::npos;
    std::string where = at == std::string::npos ? origin : origin + ":" + line_col(text, at);
    std::string literal = q0 < q1 ? " " + msg.substr(q0, q1 - q0 + 1) : "";
    throw SceneError(where + ": number" + literal +
                     " overflows a double: NaN or infinite numbers are not allowed");
  }
  return SceneReader(doc, origin, base_dir, sink).read();
}

Scene load_scene_file(const std::string& path, GraphSink* sink) {
  std::string text;
  try {
    text = read_regular_file(path, limits::kSceneFileBytes, "the scene file");
  } catch (const std::runtime_error& e) {
    throw SceneError(e.what());
  }
  return load_scene_text(text, path, folder_of(path), sink);
}

}  // namespace boxwood
