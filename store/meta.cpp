#include "store/meta.h"

#include <nlohmann/json.hpp>

#include "store/counts_json.h"
#include "store/format.h"
#include "store/record.h"
#include "store/store_error.h"

namespace boxwood {

using nlohmann::json;

namespace {

// A value of the right JSON type but not a valid one.
struct BadValue : std::runtime_error {
  using std::runtime_error::runtime_error;
};

json vec(Vec3 v) {
  return {v.x, v.y, v.z};
}

Vec3 vec(const json& j) {
  if (!j.is_array() || j.size() != 3) throw BadValue("expected [x, y, z]");
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

json materials_json(const std::vector<Material>& ms) {
  json a = json::array();
  for (const Material& m : ms)
    a.push_back({{"name", m.name},
                 {"diffuse", vec(m.diffuse)},
                 {"ambient", m.ambient},
                 {"specular", m.specular},
                 {"shininess", m.shininess},
                 {"reflect", m.reflect},
                 {"transmit", m.transmit},
                 {"ior", m.ior},
                 {"extinction", m.extinction}});
  return a;
}

std::vector<Material> materials_from(const json& a) {
  std::vector<Material> ms;
  for (const json& j : a) {
    Material m;
    m.name = j.at("name").get<std::string>();
    m.diffuse = vec(j.at("diffuse"));
    m.ambient = j.at("ambient").get<double>();
    m.specular = j.at("specular").get<double>();
    m.shininess = j.at("shininess").get<double>();
    m.reflect = j.at("reflect").get<double>();
    m.transmit = j.at("transmit").get<double>();
    m.ior = j.at("ior").get<double>();
    m.extinction = j.value("extinction", 0.0);  // stores from before fog volumes
    ms.push_back(m);
  }
  return ms;
}

json lights_json(const std::vector<Light>& ls) {
  json a = json::array();
  for (const Light& l : ls)
    a.push_back({{"type", l.kind == LightKind::Point ? "point" : "directional"},
                 {"position", vec(l.position)},
                 {"direction", vec(l.direction)},
                 {"color", vec(l.color)},
                 {"shadows", l.shadows}});
  return a;
}

std::vector<Light> lights_from(const json& a) {
  std::vector<Light> ls;
  for (const json& j : a) {
    Light l;
    std::string type = j.at("type").get<std::string>();
    if (type != "point" && type != "directional")
      throw BadValue("unknown light type '" + type + "'");
    l.kind = type == "point" ? LightKind::Point : LightKind::Directional;
    l.position = vec(j.at("position"));
    l.direction = vec(j.at("direction"));
    l.color = vec(j.at("color"));
    l.shadows = j.at("shadows").get<bool>();
    ls.push_back(l);
  }
  return ls;
}

json views_json(const std::vector<View>& vs) {
  json a = json::array();
  for (const View& v : vs)
    a.push_back({{"name", v.name},
                 {"eye", vec(v.eye)},
                 {"look", vec(v.look)},
                 {"up", vec(v.up)},
                 {"fov", v.fov}});
  return a;
}

std::vector<View> views_from(const json& a) {
  std::vector<View> vs;
  for (const json& j : a)
    vs.push_back({j.at("name").get<std::string>(), vec(j.at("eye")), vec(j.at("look")),
                  vec(j.at("up")), j.at("fov").get<double>()});
  return vs;
}

}  // namespace

MetaRows meta_rows(const Scene& s, const Edge& root, const StoreLayout& layout) {
  const Effects& e = s.effects;
  return {
      {"format", json(kStoreFormatName).dump()},
      {"format_version", json(kStoreFormatVersion).dump()},
      {"name", json(s.name).dump()},
      {"root", encode_root(root)},
      {"materials", materials_json(s.materials).dump()},
      {"lights", lights_json(s.lights).dump()},
      {"views", views_json(s.views).dump()},
      {"effects", json{{"shadows", e.shadows},
                       {"reflection", e.reflection},
                       {"refraction", e.refraction},
                       {"max_depth", e.max_depth},
                       {"volumes", e.volumes},
                       {"volume_step", e.volume_step},
                       {"volume_cutoff", e.volume_cutoff}}
                      .dump()},
      {"background", vec(s.background).dump()},
      {"ambient", vec(s.ambient).dump()},
      {"counts", counts_to_json(s.counts).dump()},
      {"generation", json(s.generation).dump()},
      {"cluster_target_bytes", json(layout.cluster_target_bytes).dump()},
      {"clusters", json(layout.clusters).dump()},
      {"nodes", json(layout.nodes).dump()},
      {"created_by", json("boxwood 0.1").dump()},
  };
}

Scene scene_from_meta(const std::map<std::string, std::string>& rows, const std::string& what,
                      StoreLayout* layout) {
  std::string key;
  auto value = [&](const char* k) -> const std::string& {
    key = k;
    auto it = rows.find(k);
    if (it == rows.end()) throw StoreError(what + ": meta." + k + " is missing");
    return it->second;
  };
  auto parsed = [&](const char* k) { return json::parse(value(k)); };
  try {
    if (parsed("format") != kStoreFormatName)
      throw StoreError(what + ": not a Boxwood store (meta.format is " + value("format") + ")");
    json version = parsed("format_version");
    if (version != kStoreFormatVersion)
      throw StoreError(what + ": store format version " + version.dump() +
                       ", but this build reads version " + std::to_string(kStoreFormatVersion) +
                       " (rebuild the store)");
    Scene s;
    s.name = parsed("name").get<std::string>();
    s.root = decode_root(value("root"), what + ": meta.root");
    s.materials = materials_from(parsed("materials"));
    s.lights = lights_from(parsed("lights"));
    s.views = views_from(parsed("views"));
    json e = parsed("effects");
    s.effects = {e.at("shadows").get<bool>(),        e.at("reflection").get<bool>(),
                 e.at("refraction").get<bool>(),     e.at("max_depth").get<int>(),
                 e.at("volumes").get<bool>(),        e.at("volume_step").get<double>(),
                 e.at("volume_cutoff").get<double>()};
    s.background = vec(parsed("background"));
    s.ambient = vec(parsed("ambient"));
    s.counts = counts_from_json(parsed("counts"));
    s.generation = parsed("generation").get<uint64_t>();
    if (s.materials.empty()) throw StoreError(what + ": meta.materials is empty");
    if (s.views.empty()) throw StoreError(what + ": meta.views is empty");
    if (layout) {
      layout->cluster_target_bytes = parsed("cluster_target_bytes").get<uint64_t>();
      layout->clusters = parsed("clusters").get<uint64_t>();
      layout->nodes = parsed("nodes").get<uint64_t>();
    }
    return s;
  } catch (const json::exception& e) {
    throw StoreError(what + ": meta." + key + " is malformed (" + e.what() + ")");
  } catch (const BadValue& e) {
    throw StoreError(what + ": meta." + key + " is malformed (" + e.what() + ")");
  }
}

}  // namespace boxwood
