#include "scenes/scene_reader.h"

#include <cmath>

#include "base/paths.h"
#include "core/graph_stats.h"
#include "scenes/definition_types.h"
#include "scenes/scene_json.h"

namespace boxwood {

SceneReader::SceneReader(const Json& doc, std::string origin, std::string base_dir, GraphSink* sink)
    : doc_(doc), origin_(std::move(origin)), base_dir_(std::move(base_dir)), sink_(sink) {}

void SceneReader::fail(const std::string& where, const std::string& what) const {
  throw SceneError(origin_ + ": " + where + ": " + what);
}

void SceneReader::only_keys(const Json& j, const std::string& where,
                            std::initializer_list<const char*> keys) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) fail(where, "unknown key '" + it.key() + "'");
  }
}

double SceneReader::number(const Json& j, const std::string& where) const {
  if (!j.is_number()) fail(where, "expected a number");
  double v = j.get<double>();
  if (!std::isfinite(v)) fail(where, "NaN or infinite numbers are not allowed");
  return v;
}

double SceneReader::number_or(const Json& j, const char* key, double fallback,
                              const std::string& where) {
  return j.contains(key) ? number(j[key], where + "." + key) : fallback;
}

Vec3 SceneReader::vec3(const Json& j, const std::string& where) const {
  if (!j.is_array() || j.size() != 3) fail(where, "expected an array of 3 numbers");
  return {number(j[0], where + "[0]"), number(j[1], where + "[1]"), number(j[2], where + "[2]")};
}

const Json& SceneReader::object(const Json& j, const std::string& where) const {
  if (!j.is_object()) fail(where, "expected an object");
  return j;
}

const Json& SceneReader::array(const Json& j, const std::string& where) const {
  if (!j.is_array()) fail(where, "expected an array");
  return j;
}

std::string SceneReader::string(const Json& j, const std::string& where) const {
  if (!j.is_string()) fail(where, "expected a string");
  return j.get<std::string>();
}

int SceneReader::integer_or(const Json& j, const char* key, int fallback, int lo, int hi,
                            const std::string& where) {
  if (!j.contains(key)) return fallback;
  std::string w = where + "." + key;
  double v = number(j[key], w);
  if (v < lo || v > hi || v != std::floor(v))
    fail(w, "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi));
  return static_cast<int>(v);
}

bool SceneReader::boolean_or(const Json& j, const char* key, bool fallback,
                             const std::string& where) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_boolean()) fail(where + "." + key, "expected true or false");
  return j[key].get<bool>();
}

const Json& SceneReader::required(const Json& def, const char* key, const std::string& where,
                                  const std::string& why) const {
  if (!def.contains(key)) fail(where, why);
  return def[key];
}

std::string SceneReader::file_path(const std::string& name) const {
  return path_in(base_dir_, name);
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
               "extinction", "scatter", "absorb"});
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
    if (m.contains("scatter") || m.contains("absorb")) {
      // A medium by its coefficients (vdb_render's): it removes scatter +
      // absorb per unit length at density 1 and scatters the first part of
      // it, tinted by `diffuse` (white unless given).
      if (m.contains("extinction"))
        fail(w, "give \"extinction\" or \"scatter\" and \"absorb\", not both");
      double sigma_s = number_or(m, "scatter", 0, w), sigma_a = number_or(m, "absorb", 0, w);
      if (sigma_s < 0 || sigma_a < 0) fail(w, "coefficients must not be negative");
      if (!(sigma_s + sigma_a > 0)) fail(w, "a medium needs scatter + absorb > 0");
      mat.extinction = sigma_s + sigma_a;
      if (!m.contains("diffuse")) mat.diffuse = {1, 1, 1};
      mat.diffuse = mat.diffuse * (sigma_s / mat.extinction);
    }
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

uint32_t SceneReader::material_of(const Json& def, const std::string& where) {
  if (!def.contains("material")) return 0;
  return material(string(def["material"], where + ".material"), where + ".material");
}

Affine SceneReader::transform(const Json& ref, const std::string& where) {
  Affine place;
  if (!ref.contains("transform")) return place;
  std::string w = where + ".transform";
  const Json& ops = array(ref["transform"], w);
  for (size_t i = 0; i < ops.size(); ++i) {
    std::string wi = w + "[" + std::to_string(i) + "]";
    const Json& op = object(ops[i], wi);
    if (op.size() != 1) fail(wi, "expected one of translate, rotate, scale, matrix");
    Affine step;
    if (op.contains("translate")) {
      step = Affine::translate(vec3(op["translate"], wi + ".translate"));
    } else if (op.contains("rotate")) {
      const Json& r = object(op["rotate"], wi + ".rotate");
      only_keys(r, wi + ".rotate", {"axis", "degrees"});
      if (!r.contains("axis") || !r.contains("degrees"))
        fail(wi + ".rotate", "needs axis and degrees");
      Vec3 axis = vec3(r["axis"], wi + ".rotate.axis");
      if (length(axis) == 0) fail(wi + ".rotate.axis", "must not be zero");
      step = Affine::rotate(axis, number(r["degrees"], wi + ".rotate.degrees"));
    } else if (op.contains("scale")) {
      const Json& s = op["scale"];
      Vec3 v = s.is_array() ? vec3(s, wi + ".scale") : Vec3{1, 1, 1} * number(s, wi + ".scale");
      if (v.x == 0 || v.y == 0 || v.z == 0) fail(wi + ".scale", "a zero scale is singular");
      step = Affine::scale(v);
    } else if (op.contains("matrix")) {
      const Json& m = op["matrix"];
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

Part SceneReader::reference(const Json& ref, const std::string& where) {
  object(ref, where);
  if (ref.contains("type")) {
    // An inline definition: its "transform" belongs to the reference (the caller reads it).
    Json def = ref;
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

Part SceneReader::build(const Json& def, const std::string& w) {
  object(def, w);
  if (!def.contains("type")) fail(w, "needs a \"type\"");
  std::string type = string(def["type"], w + ".type");
  const DefinitionType* t = find_definition_type(type);
  if (!t)
    fail(w + ".type",
         "unknown definition type '" + type + "' (have: " + definition_type_names() + ")");
  try {
    return t->read(*this, def, w);
  } catch (const std::invalid_argument& e) {
    fail(w, e.what());
  }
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
  const Json& lights = array(doc_["lights"], "lights");
  for (size_t i = 0; i < lights.size(); ++i) {
    std::string w = "lights[" + std::to_string(i) + "]";
    const Json& l = object(lights[i], w);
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
  const Json& e = doc_["effects"];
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
    if (it.key() == "volume_step") {  // voxels, where a medium's density varies
      double v = number(it.value(), w + ".volume_step");
      if (!(v >= 1.0 / 64 && v <= 64)) fail(w + ".volume_step", "must be from 1/64 to 64 voxels");
      s.effects.volume_step = v;
      continue;
    }
    if (it.key() == "volume_cutoff") {  // the light left under which a ray stops
      double v = number(it.value(), w + ".volume_cutoff");
      if (!(v >= 0 && v < 1)) fail(w + ".volume_cutoff", "must be from 0 to below 1");
      s.effects.volume_cutoff = v;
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
  const Json& root = array(doc_["root"], "root");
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

}  // namespace boxwood
