#include "scenes/scene_json.h"

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "base/paths.h"
#include "core/graph_stats.h"
#include "core/tree_expander.h"
#include "scenes/bpt.h"
#include "scenes/city.h"
#include "scenes/mesh_definition.h"
#include "scenes/patch_set.h"
#include "scenes/teapot_data.h"
#include "scenes/vdb_import.h"

namespace boxwood {

using json = nlohmann::ordered_json;  // keeps the file's order (views: the first is the default)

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

class SceneReader {
 public:
  SceneReader(const json& doc, std::string origin, std::string base_dir, GraphSink* sink)
      : doc_(doc), origin_(std::move(origin)), base_dir_(std::move(base_dir)), sink_(sink) {}

  Scene read();

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw SceneError(origin_ + ": " + where + ": " + what);
  }
  void only_keys(const json& j, const std::string& where, std::initializer_list<const char*> keys);
  double number(const json& j, const std::string& where) const;
  double number_or(const json& j, const char* key, double fallback, const std::string& where);
  Vec3 vec3(const json& j, const std::string& where) const;
  const json& object(const json& j, const std::string& where) const;
  const json& array(const json& j, const std::string& where) const;
  std::string string(const json& j, const std::string& where) const;

  void read_materials();
  uint32_t material(const std::string& name, const std::string& where);
  uint32_t material_of(const json& def, const std::string& where);
  Affine transform(const json& ref, const std::string& where);
  Part reference(const json& ref, const std::string& where);
  Part definition(const std::string& name);
  Part build(const json& def, const std::string& where);
  uint32_t generated_material(const std::string& name, const Material& m);
  void read_lights(Scene& s);
  void read_views(Scene& s);
  void read_effects(Scene& s);

  const json& doc_;
  std::string origin_, base_dir_;
  GraphSink* sink_;
  MemoryGraph* graph_ = nullptr;
  std::unique_ptr<GraphBuilder> builder_;
  std::vector<Material> materials_;
  std::map<std::string, uint32_t> material_index_;
  std::map<std::string, Part> built_;
  std::set<std::string> building_;  // definitions being built: a repeat is a cycle
  uint64_t merged_ = 0;             // nodes automatic sharing did not store again
};

void SceneReader::only_keys(const json& j, const std::string& where,
                            std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) fail(where, "unknown key '" + it.key() + "'");
  }
}

double SceneReader::number(const json& j, const std::string& where) const {
  if (!j.is_number()) fail(where, "expected a number");
  double v = j.get<double>();
  if (!std::isfinite(v)) fail(where, "NaN or infinite numbers are not allowed");
  return v;
}

double SceneReader::number_or(const json& j, const char* key, double fallback,
                              const std::string& where) {
  return j.contains(key) ? number(j[key], where + "." + key) : fallback;
}

Vec3 SceneReader::vec3(const json& j, const std::string& where) const {
  if (!j.is_array() || j.size() != 3) fail(where, "expected an array of 3 numbers");
  return {number(j[0], where + "[0]"), number(j[1], where + "[1]"), number(j[2], where + "[2]")};
}

const json& SceneReader::object(const json& j, const std::string& where) const {
  if (!j.is_object()) fail(where, "expected an object");
  return j;
}

const json& SceneReader::array(const json& j, const std::string& where) const {
  if (!j.is_array()) fail(where, "expected an array");
  return j;
}

std::string SceneReader::string(const json& j, const std::string& where) const {
  if (!j.is_string()) fail(where, "expected a string");
  return j.get<std::string>();
}

void SceneReader::read_materials() {
  materials_.push_back(Material{});  // index 0: "default"
  material_index_["default"] = 0;
  if (!doc_.contains("materials")) return;
  for (const auto& [name, m] : object(doc_["materials"], "materials").items()) {
    std::string w = "materials." + name;
    object(m, w);
    only_keys(m, w,
              {"diffuse", "ambient", "specular", "shininess", "reflect", "transmit", "ior",
               "extinction"});
    Material mat;
    mat.name = name;
    if (m.contains("diffuse")) mat.diffuse = vec3(m["diffuse"], w + ".diffuse");
    mat.ambient = number_or(m, "ambient", mat.ambient, w);
    mat.specular = number_or(m, "specular", mat.specular, w);
    mat.shininess = number_or(m, "shininess", mat.shininess, w);
    mat.reflect = number_or(m, "reflect", mat.reflect, w);
    mat.transmit = number_or(m, "transmit", mat.transmit, w);
    mat.ior = number_or(m, "ior", mat.ior, w);
    mat.extinction = number_or(m, "extinction", mat.extinction, w);
    if (mat.ior <= 0) fail(w + ".ior", "must be positive");
    for (double v : {mat.ambient, mat.specular, mat.reflect, mat.transmit, mat.extinction})
      if (v < 0) fail(w, "coefficients must not be negative");
    if (name == "default") {
      materials_[0] = mat;
    } else {
      material_index_[name] = static_cast<uint32_t>(materials_.size());
      materials_.push_back(mat);
    }
  }
}

uint32_t SceneReader::material(const std::string& name, const std::string& where) {
  auto it = material_index_.find(name);
  if (it == material_index_.end()) fail(where, "unknown material '" + name + "'");
  return it->second;
}

uint32_t SceneReader::material_of(const json& def, const std::string& where) {
  if (!def.contains("material")) return 0;
  return material(string(def["material"], where + ".material"), where + ".material");
}

Affine SceneReader::transform(const json& ref, const std::string& where) {
  Affine place;
  if (!ref.contains("transform")) return place;
  std::string w = where + ".transform";
  const json& ops = array(ref["transform"], w);
  for (size_t i = 0; i < ops.size(); ++i) {
    std::string wi = w + "[" + std::to_string(i) + "]";
    const json& op = object(ops[i], wi);
    if (op.size() != 1) fail(wi, "expected one of translate, rotate, scale, matrix");
    Affine step;
    if (op.contains("translate")) {
      step = Affine::translate(vec3(op["translate"], wi + ".translate"));
    } else if (op.contains("rotate")) {
      const json& r = object(op["rotate"], wi + ".rotate");
      only_keys(r, wi + ".rotate", {"axis", "degrees"});
      if (!r.contains("axis") || !r.contains("degrees"))
        fail(wi + ".rotate", "needs axis and degrees");
      Vec3 axis = vec3(r["axis"], wi + ".rotate.axis");
      if (length(axis) == 0) fail(wi + ".rotate.axis", "must not be zero");
      step = Affine::rotate(axis, number(r["degrees"], wi + ".rotate.degrees"));
    } else if (op.contains("scale")) {
      const json& s = op["scale"];
      Vec3 v = s.is_array() ? vec3(s, wi + ".scale") : Vec3{1, 1, 1} * number(s, wi + ".scale");
      if (v.x == 0 || v.y == 0 || v.z == 0) fail(wi + ".scale", "a zero scale is singular");
      step = Affine::scale(v);
    } else if (op.contains("matrix")) {
      const json& m = op["matrix"];
      if (!m.is_array() || m.size() != 12)
        fail(wi + ".matrix", "expected 12 numbers (3 rows of 4)");
      for (int k = 0; k < 12; ++k) step.m[k / 4][k % 4] = number(m[k], wi + ".matrix");
      if (!step.inverse()) fail(wi + ".matrix", "the matrix is singular");
    } else {
      fail(wi, "unknown transform '" + op.begin().key() + "'");
    }
    place = compose(step, place);  // listed in the order they apply
  }
  return place;
}

Part SceneReader::reference(const json& ref, const std::string& where) {
  object(ref, where);
  if (ref.contains("type")) {
    // An inline definition: its "transform" belongs to the reference (the caller reads it).
    json def = ref;
    def.erase("transform");
    return build(def, where);
  }
  only_keys(ref, where, {"ref", "transform"});
  if (!ref.contains("ref")) fail(where, "a reference needs \"ref\" (or an inline \"type\")");
  std::string name = string(ref["ref"], where + ".ref");
  if (!doc_.contains("definitions") || !doc_["definitions"].contains(name))
    fail(where + ".ref", "unknown definition '" + name + "'");
  return definition(name);
}

Part SceneReader::definition(const std::string& name) {
  if (auto it = built_.find(name); it != built_.end()) return it->second;
  std::string w = "definitions." + name;
  if (building_.count(name)) fail(w, "refers to itself (a cycle)");
  building_.insert(name);
  Part p = build(doc_["definitions"][name], w);
  building_.erase(name);
  built_[name] = p;
  return p;
}

Part SceneReader::build(const json& def, const std::string& w) {
  object(def, w);
  if (!def.contains("type")) fail(w, "needs a \"type\"");
  std::string type = string(def["type"], w + ".type");
  try {
    if (type == "group") {
      only_keys(def, w, {"type", "children"});
      if (!def.contains("children")) fail(w, "a group needs \"children\"");
      const json& kids = array(def["children"], w + ".children");
      if (kids.empty()) fail(w + ".children", "a group needs at least one child");
      std::vector<Placed> placed;
      for (size_t i = 0; i < kids.size(); ++i) {
        std::string wi = w + ".children[" + std::to_string(i) + "]";
        Part child = reference(kids[i], wi);
        placed.push_back({child, transform(kids[i], wi)});
      }
      return builder_->group(placed);
    }
    if (type == "box") {
      only_keys(def, w, {"type", "size", "material"});
      if (!def.contains("size")) fail(w, "a box needs \"size\"");
      return builder_->cuboid(vec3(def["size"], w + ".size"), material_of(def, w));
    }
    if (type == "rect") {
      only_keys(def, w, {"type", "size", "material"});
      const json& s = def.contains("size") ? def["size"] : json();
      if (!s.is_array() || s.size() != 2) fail(w + ".size", "expected [width, height]");
      return builder_->rect(number(s[0], w + ".size[0]"), number(s[1], w + ".size[1]"),
                            material_of(def, w));
    }
    if (type == "polygon") {
      only_keys(def, w, {"type", "points", "material"});
      if (!def.contains("points")) fail(w, "a polygon needs \"points\"");
      const json& pts = array(def["points"], w + ".points");
      std::vector<Vec3> v;
      for (size_t i = 0; i < pts.size(); ++i)
        v.push_back(vec3(pts[i], w + ".points[" + std::to_string(i) + "]"));
      return builder_->polygon(v, material_of(def, w));
    }
    if (type == "city") {
      only_keys(def, w, {"type", "size", "seed", "unique"});
      CityOptions o;
      double size = number_or(def, "size", 0, w);
      if (size < 0 || size > 12 || size != std::floor(size))
        fail(w + ".size", "must be an integer from 0 to 12");
      o.size = static_cast<int>(size);
      o.seed = static_cast<uint32_t>(number_or(def, "seed", o.seed, w));
      if (def.contains("unique")) {
        if (!def["unique"].is_boolean()) fail(w + ".unique", "expected true or false");
        o.unique = def["unique"].get<bool>();
      }
      GeneratorContext ctx{*builder_, [this](const std::string& name, const Material& m) {
                             return generated_material(name, m);
                           }};
      return build_city(ctx, o);
    }
    if (type == "bezier") {
      only_keys(def, w, {"type", "file", "material"});
      if (!def.contains("file")) fail(w, "a bezier definition needs \"file\" (a .bpt file)");
      std::string file = string(def["file"], w + ".file");
      auto patches = file == "builtin:teapot"
                         ? parse_bpt(kTeapotBpt, "builtin:teapot")
                         : read_bpt_file(path_in(base_dir_, file));
      return add_patch_set(*builder_, patches, material_of(def, w));
    }
    if (type == "tree") {
      only_keys(def, w, {"type", "seed", "depth", "bark", "leaf"});
      TreeParams t;
      double depth = number_or(def, "depth", t.depth, w);
      if (depth < 0 || depth > 10 || depth != std::floor(depth))
        fail(w + ".depth", "must be an integer from 0 to 10");
      t.depth = static_cast<int>(depth);
      double seed = number_or(def, "seed", t.seed, w);
      if (seed < 0 || seed > 1e9 || seed != std::floor(seed))
        fail(w + ".seed", "must be a whole number from 0 to 10^9");
      t.seed = static_cast<uint32_t>(seed);
      t.bark = def.contains("bark") ? material(string(def["bark"], w + ".bark"), w + ".bark") : 0;
      t.leaf = def.contains("leaf") ? material(string(def["leaf"], w + ".leaf"), w + ".leaf") : 0;
      register_tree_expander();
      return add_tree(*builder_, t);
    }
    if (type == "mesh") {
      MeshContext mc{
          *graph_, *builder_, base_dir_,
          [&](const std::string& n) { return material(n, w + ".material"); },
          [this](const std::string& n, const Material& m) { return generated_material(n, m); }};
      MeshStats stats;
      Part p = build_mesh_definition(def, mc, &stats);
      merged_ += stats.merged;
      return p;
    }
    if (type == "vdb") {
      only_keys(def, w, {"type", "file", "grid", "material", "accuracy", "voxel", "fog"});
      if (!def.contains("file")) fail(w, "a vdb definition needs \"file\" (a .vdb file)");
      VdbDefinition v;
      v.file = string(def["file"], w + ".file");
      bool builtin = v.file == "builtin:vdb" || v.file == "builtin:fog";
      if (!builtin && v.file.front() != '/') v.file = base_dir_ + "/" + v.file;
      if (def.contains("grid")) v.grid = string(def["grid"], w + ".grid");
      if (def.contains("accuracy")) {
        std::string a = string(def["accuracy"], w + ".accuracy");
        if (a != "box" && a != "refined") fail(w + ".accuracy", "expected \"box\" or \"refined\"");
        v.accuracy = a == "box" ? VdbAccuracy::Box : VdbAccuracy::Refined;
      }
      if (def.contains("voxel") && !builtin)
        fail(w + ".voxel", "only a builtin grid takes a voxel size (a file has its own)");
      v.voxel = number_or(def, "voxel", v.voxel, w);
      v.material = material_of(def, w);
      if (def.contains("fog")) {
        if (!def["fog"].is_boolean()) fail(w + ".fog", "expected true or false");
        v.fog = def["fog"].get<bool>();
      }
      if (v.fog && !(materials_[v.material].extinction > 0))
        fail(w + ".material", "a fog needs a material with \"extinction\" > 0");
      return add_vdb(*builder_, v);
    }
  } catch (const std::invalid_argument& e) {
    fail(w, e.what());
  }
  fail(w + ".type", "unknown definition type '" + type + "'");
}

uint32_t SceneReader::generated_material(const std::string& name, const Material& m) {
  auto it = material_index_.find(name);
  if (it != material_index_.end()) return it->second;
  Material named = m;
  named.name = name;
  material_index_[name] = static_cast<uint32_t>(materials_.size());
  materials_.push_back(named);
  return material_index_[name];
}

void SceneReader::read_lights(Scene& s) {
  if (!doc_.contains("lights")) return;
  const json& lights = array(doc_["lights"], "lights");
  for (size_t i = 0; i < lights.size(); ++i) {
    std::string w = "lights[" + std::to_string(i) + "]";
    const json& l = object(lights[i], w);
    only_keys(l, w, {"type", "position", "direction", "color", "shadows"});
    Light light;
    std::string type = l.contains("type") ? string(l["type"], w + ".type") : "point";
    if (type == "point") {
      light.kind = LightKind::Point;
      if (!l.contains("position")) fail(w, "a point light needs \"position\"");
      light.position = vec3(l["position"], w + ".position");
    } else if (type == "directional") {
      light.kind = LightKind::Directional;
      if (!l.contains("direction")) fail(w, "a directional light needs \"direction\"");
      light.direction = vec3(l["direction"], w + ".direction");
      if (length(light.direction) == 0) fail(w + ".direction", "must not be zero");
    } else {
      fail(w + ".type", "expected \"point\" or \"directional\"");
    }
    if (l.contains("color")) light.color = vec3(l["color"], w + ".color");
    if (l.contains("shadows")) {
      if (!l["shadows"].is_boolean()) fail(w + ".shadows", "expected true or false");
      light.shadows = l["shadows"].get<bool>();
    }
    s.lights.push_back(light);
  }
}

void SceneReader::read_views(Scene& s) {
  if (!doc_.contains("views")) return;
  for (const auto& [name, v] : object(doc_["views"], "views").items()) {
    std::string w = "views." + name;
    object(v, w);
    only_keys(v, w, {"eye", "look", "up", "fov"});
    if (!v.contains("eye") || !v.contains("look")) fail(w, "a view needs eye and look");
    View view;
    view.name = name;
    view.eye = vec3(v["eye"], w + ".eye");
    view.look = vec3(v["look"], w + ".look");
    if (v.contains("up")) view.up = vec3(v["up"], w + ".up");
    view.fov = number_or(v, "fov", view.fov, w);
    if (!(view.fov > 0 && view.fov < 180)) fail(w + ".fov", "must be in (0, 180) degrees");
    if (length(view.look - view.eye) == 0) fail(w, "eye equals look");
    if (length(cross(view.look - view.eye, view.up)) == 0)
      fail(w + ".up", "is parallel to the view direction");
    s.views.push_back(view);
  }
}

void SceneReader::read_effects(Scene& s) {
  if (!doc_.contains("effects")) return;
  const json& e = doc_["effects"];
  const std::string w = "effects";
  auto set = [&](const std::string& name, const std::string& where) {
    if (name == "shadows")
      s.effects.shadows = true;
    else if (name == "reflection")
      s.effects.reflection = true;
    else if (name == "refraction")
      s.effects.refraction = true;
    else if (name == "volumes")
      s.effects.volumes = true;
    else
      fail(where, "unknown effect '" + name + "' (shadows, reflection, refraction, volumes)");
  };
  if (e.is_array()) {
    for (size_t i = 0; i < e.size(); ++i) {
      std::string wi = w + "[" + std::to_string(i) + "]";
      set(string(e[i], wi), wi);
    }
    return;
  }
  object(e, w);
  for (auto it = e.begin(); it != e.end(); ++it) {
    if (it.key() == "max_depth") {
      double d = number(it.value(), w + ".max_depth");
      if (d < 0 || d > 64 || d != std::floor(d))
        fail(w + ".max_depth", "must be an integer from 0 to 64");
      s.effects.max_depth = static_cast<int>(d);
      continue;
    }
    if (!it.value().is_boolean()) fail(w + "." + it.key(), "expected true or false");
    if (it.key() == "volumes")  // on by default: a medium's scene may turn it off
      s.effects.volumes = it.value().get<bool>();
    else if (it.value().get<bool>())
      set(it.key(), w + "." + it.key());
  }
}

Scene SceneReader::read() {
  object(doc_, "the document");
  only_keys(doc_, "the document",
            {"name", "materials", "definitions", "root", "lights", "views", "effects", "background",
             "ambient"});
  if (doc_.contains("definitions")) object(doc_["definitions"], "definitions");
  read_materials();
  auto graph = std::make_shared<MemoryGraph>();
  graph_ = graph.get();
  builder_ = std::make_unique<GraphBuilder>(*graph_, materials_);
  builder_->set_sink(sink_);

  if (!doc_.contains("root")) fail("root", "a scene needs a \"root\" list of references");
  const json& root = array(doc_["root"], "root");
  if (root.empty()) fail("root", "is empty");
  std::vector<Placed> placed;
  for (size_t i = 0; i < root.size(); ++i) {
    std::string wi = "root[" + std::to_string(i) + "]";
    placed.push_back({reference(root[i], wi), transform(root[i], wi)});
  }
  Part top = placed.size() == 1 && placed[0].place.m == Affine{}.m ? placed[0].part
                                                                   : builder_->group(placed);

  Scene s;
  s.name = doc_.contains("name") ? string(doc_["name"], "name") : origin_;
  s.nodes = graph;
  s.root = builder_->root_edge(top);
  s.materials = materials_;
  if (doc_.contains("background")) s.background = vec3(doc_["background"], "background");
  if (doc_.contains("ambient")) s.ambient = vec3(doc_["ambient"], "ambient");
  read_lights(s);
  read_views(s);
  read_effects(s);
  if (sink_) {
    builder_->checkpoint(top);  // whatever no checkpoint has taken yet
    s.counts = sink_->counts(top.node);
  } else {
    s.counts = count_nodes(*graph, s.root.child);
  }
  s.counts.merged = merged_;
  if (s.views.empty()) {
    // A default view: the whole scene from above a corner.
    Vec3 lo, hi;
    scene_bounds(s, &lo, &hi);
    Vec3 c = (lo + hi) / 2;
    double r = length(hi - lo) / 2;
    s.views.push_back({"default", c + Vec3{1.2, -1.6, 1.0} * r, c, {0, 0, 1}, 45});
  }
  return s;
}

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& origin,
                      const std::string& base_dir, GraphSink* sink) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string msg = e.what();
    // nlohmann's message starts with its own prefix; keep only the reason.
    if (auto p = msg.find("syntax error"); p != std::string::npos) msg = msg.substr(p);
    throw SceneError(origin + ":" + line_col(text, e.byte == 0 ? 0 : e.byte - 1) +
                     ": malformed JSON: " + msg);
  } catch (const json::out_of_range& e) {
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
