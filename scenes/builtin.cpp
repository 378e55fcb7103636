#include "scenes/builtin.h"

#include <charconv>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "scenes/city.h"
#include "scenes/scene_json.h"

namespace boxwood {

using nlohmann::json;

namespace {

std::map<std::string, std::string> parse_options(const std::string& name, const std::string& q) {
  std::map<std::string, std::string> out;
  size_t i = 0;
  while (i < q.size()) {
    size_t amp = q.find('&', i);
    std::string kv = q.substr(i, amp == std::string::npos ? std::string::npos : amp - i);
    size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw SceneError("builtin:" + name + ": option '" + kv + "' is not key=value");
    out[kv.substr(0, eq)] = kv.substr(eq + 1);
    if (amp == std::string::npos) break;
    i = amp + 1;
  }
  return out;
}

long integer(const std::string& name, const std::string& key, const std::string& v, long lo,
             long hi) {
  long x = 0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || x < lo || x > hi)
    throw SceneError("builtin:" + name + ": " + key + " must be an integer from " +
                     std::to_string(lo) + " to " + std::to_string(hi) + ", got '" + v + "'");
  return x;
}

json city_scene(const std::map<std::string, std::string>& opts) {
  json city = {{"type", "city"}, {"size", 0}, {"seed", 1}, {"unique", false}};
  for (const auto& [k, v] : opts) {
    if (k == "size")
      city["size"] = integer("city", k, v, 0, 12);
    else if (k == "seed")
      city["seed"] = integer("city", k, v, 0, 1000000);
    else if (k == "unique")
      city["unique"] = integer("city", k, v, 0, 1) == 1;
    else
      throw SceneError("builtin:city: unknown option '" + k + "' (size, seed, unique)");
  }
  int size = city["size"];
  double extent = kDistrictSize * std::pow(2.0, size);  // the whole city, for the overview
  double c = (extent - kDistrictSize) / 2;
  return {
      {"name", "city"},
      {"definitions", {{"city", city}}},
      {"root", json::array({{{"ref", "city"}}})},
      {"lights", json::array({{{"type", "directional"},
                               {"direction", {0.55, -0.45, -0.70}},
                               {"color", {1.0, 0.95, 0.86}}}})},
      {"ambient", {0.28, 0.30, 0.34}},
      {"background", {0.55, 0.68, 0.86}},
      {"effects", {{"shadows", true}, {"reflection", true}, {"max_depth", 3}}},
      {"views",
       {{"default", {{"eye", {-480, -620, 330}}, {"look", {0, -20, 20}}, {"fov", 55}}},
        {"street", {{"eye", {0.5, -262, 1.7}}, {"look", {0, 0, 25}}, {"fov", 70}}},
        {"river", {{"eye", {-260, -345, 6}}, {"look", {0, -150, 40}}, {"fov", 60}}},
        {"top", {{"eye", {0, 0, 1400}}, {"look", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fov", 30}}},
        {"overview",
         {{"eye", {c - 0.75 * extent, c - 0.95 * extent, 0.6 * extent}},
          {"look", {c, c, 0}},
          {"fov", 50}}}}},
  };
}

json teapot_scene(const std::map<std::string, std::string>& opts) {
  if (!opts.empty()) throw SceneError("builtin:teapot: takes no options");
  return json::parse(R"({
    "name": "teapot",
    "materials": {
      "porcelain": {"diffuse": [0.82, 0.80, 0.74], "specular": 0.6, "shininess": 60},
      "floor": {"diffuse": [0.35, 0.38, 0.42], "reflect": 0.2}
    },
    "definitions": {
      "teapot": {"type": "bezier", "file": "builtin:teapot", "material": "porcelain"},
      "floor": {"type": "rect", "size": [24, 24], "material": "floor"}
    },
    "root": [{"ref": "teapot"}, {"ref": "floor"}],
    "lights": [{"type": "point", "position": [-6, -8, 10], "color": [0.9, 0.88, 0.82]},
               {"type": "directional", "direction": [0.4, 0.6, -0.5], "color": [0.25, 0.25, 0.3],
                "shadows": false}],
    "ambient": [0.12, 0.12, 0.14],
    "background": [0.04, 0.05, 0.07],
    "effects": {"shadows": true, "reflection": true, "max_depth": 2},
    "views": {
      "default": {"eye": [2.5, -9, 5], "look": [0.2, 0, 1.4], "fov": 40},
      "spout": {"eye": [6.5, -3, 2.6], "look": [2.6, 0, 1.6], "fov": 30},
      "lid": {"eye": [0.01, 0, 9], "look": [0, 0, 2.4], "up": [0, 1, 0], "fov": 25},
      "side": {"eye": [0.2, -10, 1.6], "look": [0.2, 0, 1.6], "fov": 45}
    }
  })");
}

// A level set made with OpenVDB's tools (vdb_import.cpp) on a floor.
json vdb_scene(const std::map<std::string, std::string>& opts) {
  json def = {{"type", "vdb"}, {"file", "builtin:vdb"}, {"material", "clay"}};
  for (const auto& [k, v] : opts) {
    if (k == "coarse")  // voxels 2^coarse times the finest's
      def["voxel"] = 0.02 * std::pow(2.0, integer("vdb", k, v, 0, 4));
    else if (k == "refined")
      def["accuracy"] = integer("vdb", k, v, 0, 1) == 1 ? "refined" : "box";
    else if (k == "fog" && integer("vdb", k, v, 0, 1) == 1)  // the shape as a medium
      def.update({{"file", "builtin:fog"}, {"fog", true}, {"material", "smoke"}});
    else if (k != "fog")
      throw SceneError("builtin:vdb: unknown option '" + k + "' (coarse, refined, fog)");
  }
  json s = json::parse(R"({
    "name": "vdb",
    "materials": {
      "clay": {"diffuse": [0.78, 0.52, 0.36], "specular": 0.35, "shininess": 30},
      "floor": {"diffuse": [0.40, 0.42, 0.45]}
    },
    "definitions": {"floor": {"type": "rect", "size": [10, 10], "material": "floor"}},
    "root": [{"ref": "shape"}, {"ref": "floor", "transform": [{"translate": [0, 0, -1.6]}]}],
    "lights": [{"type": "point", "position": [-4, -6, 7], "color": [0.9, 0.88, 0.82]}],
    "ambient": [0.15, 0.15, 0.17],
    "background": [0.05, 0.06, 0.08],
    "effects": {"shadows": true, "max_depth": 2},
    "views": {
      "default": {"eye": [3.2, -5.2, 2.6], "look": [0, 0, 0], "fov": 40},
      "near": {"eye": [-2.6, -3.0, 1.4], "look": [-0.5, -0.4, 0.3], "fov": 30}
    }
  })");
  s["definitions"]["shape"] = def;
  // Only a scene with fog has a medium (so only it plans for volumes).
  if (def.contains("fog"))
    s["materials"]["smoke"] = {{"diffuse", {0.85, 0.85, 0.9}}, {"extinction", 1.0}};
  return s;
}

}  // namespace

std::vector<std::string> builtin_names() {
  return {"city", "teapot", "vdb"};
}

Scene load_builtin(const std::string& spec, GraphSink* sink) {
  size_t q = spec.find('?');
  std::string name = spec.substr(0, q);
  auto opts = q == std::string::npos ? std::map<std::string, std::string>{}
                                     : parse_options(name, spec.substr(q + 1));
  if (name == "city") {
    Scene s = load_scene_text(city_scene(opts).dump(), "builtin:" + spec, ".", sink);
    s.name = "city";
    return s;
  }
  if (name == "teapot")
    return load_scene_text(teapot_scene(opts).dump(), "builtin:teapot", ".", sink);
  if (name == "vdb") {
    Scene s = load_scene_text(vdb_scene(opts).dump(), "builtin:" + spec, ".", sink);
    s.name = "vdb";
    return s;
  }
  std::string known;
  for (const auto& n : builtin_names()) known += (known.empty() ? "" : ", ") + n;
  throw SceneError("builtin:" + name + ": no such built-in scene (have: " + known + ")");
}

}  // namespace boxwood
