#include "scenes/scene_json.h"

#include <fstream>
#include <sstream>

#include "base/paths.h"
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

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& origin,
                      const std::string& base_dir, GraphSink* sink) {
  Json doc;
  try {
    doc = Json::parse(text);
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
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SceneError(path + ": cannot read the scene file");
  return load_scene_text(ss.str(), path, folder_of(path), sink);
}

}  // namespace boxwood
