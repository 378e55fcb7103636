#include "scenes/mesh_gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "base/paths.h"
#include "base/read_file.h"
#include "scenes/scene_limits.h"

namespace boxwood {

namespace {

// The glTF 2.0 schema's rules for the properties this importer reads, checked
// on the document itself: tinygltf passes many of them by (a byteOffset of -4
// or 1e20 wraps, a matrix of strings or `"mesh": -1` reads as absent).
class GltfSchema {
 public:
  GltfSchema(const nlohmann::json& doc, std::string path) : doc_(doc), path_(std::move(path)) {}

  void check() {
    if (!doc_.is_object()) fail("the document", "is not a JSON object");
    size_t buffers = list("buffers", [&](const nlohmann::json& b, const std::string& w) {
      integer(b, "byteLength", 1, w, true);
      if (b.contains("uri") && !b["uri"].is_string()) fail(w + ".uri", "must be a string");
    });
    size_t views = list("bufferViews", [&](const nlohmann::json& v, const std::string& w) {
      index(v, "buffer", buffers, w, true);
      integer(v, "byteOffset", 0, w, false);
      integer(v, "byteLength", 1, w, true);
      if (v.contains("byteStride")) {
        double st = integer(v, "byteStride", 4, w, false);
        if (st > 252 || std::fmod(st, 4) != 0)
          fail(w + ".byteStride", "must be a multiple of 4 from 4 to 252");
      }
    });
    size_t accessors = list("accessors", [&](const nlohmann::json& a, const std::string& w) {
      index(a, "bufferView", views, w, false);
      double offset = std::max(0.0, integer(a, "byteOffset", 0, w, false));
      double type = integer(a, "componentType", 5120, w, true);
      int size = type == 5120 || type == 5121   ? 1
                 : type == 5122 || type == 5123 ? 2
                 : type == 5125 || type == 5126 ? 4
                                                : 0;
      if (size == 0) fail(w + ".componentType", "is not a glTF component type");
      if (std::fmod(offset, size) != 0)
        fail(w + ".byteOffset", "must be a multiple of the component size");
      integer(a, "count", 1, w, true);
      static const char* kTypes[] = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};
      if (!a.contains("type") || !a["type"].is_string()) fail(w + ".type", "must be a string");
      bool known = false;
      for (const char* t : kTypes) known = known || a["type"] == t;
      if (!known) fail(w + ".type", "is not a glTF accessor type");
    });
    size_t materials = list("materials", [&](const nlohmann::json& m, const std::string& w) {
      if (!m.contains("pbrMetallicRoughness")) return;
      const nlohmann::json& p = m["pbrMetallicRoughness"];
      if (!p.is_object()) fail(w + ".pbrMetallicRoughness", "must be an object");
      numbers(p, "baseColorFactor", 4, w + ".pbrMetallicRoughness", 0, 1);
      numbers(p, "metallicFactor", 0, w + ".pbrMetallicRoughness", 0, 1);
      numbers(p, "roughnessFactor", 0, w + ".pbrMetallicRoughness", 0, 1);
    });
    size_t meshes = list("meshes", [&](const nlohmann::json& m, const std::string& w) {
      if (!m.contains("primitives") || !m["primitives"].is_array() || m["primitives"].empty())
        fail(w + ".primitives", "must be a non-empty array");
      for (size_t i = 0; i < m["primitives"].size(); ++i) {
        const nlohmann::json& p = m["primitives"][i];
        std::string wp = w + ".primitives[" + std::to_string(i) + "]";
        if (!p.is_object()) fail(wp, "must be an object");
        if (!p.contains("attributes") || !p["attributes"].is_object())
          fail(wp + ".attributes", "must be an object");
        for (auto it = p["attributes"].begin(); it != p["attributes"].end(); ++it)
          index(p["attributes"], it.key().c_str(), accessors, wp + ".attributes", true);
        index(p, "indices", accessors, wp, false);
        index(p, "material", materials, wp, false);
        if (p.contains("mode") && integer(p, "mode", 0, wp, false) > 6)
          fail(wp + ".mode", "must be from 0 to 6");
      }
    });
    size_t nodes = doc_.contains("nodes") && doc_["nodes"].is_array() ? doc_["nodes"].size() : 0;
    list("nodes", [&](const nlohmann::json& n, const std::string& w) {
      index(n, "mesh", meshes, w, false);
      indices(n, "children", nodes, w);
      numbers(n, "matrix", 16, w, -kHuge, kHuge);
      numbers(n, "translation", 3, w, -kHuge, kHuge);
      numbers(n, "scale", 3, w, -kHuge, kHuge);
      numbers(n, "rotation", 4, w, -1, 1);
    });
    size_t scenes = list("scenes", [&](const nlohmann::json& sc, const std::string& w) {
      indices(sc, "nodes", nodes, w);
    });
    if (doc_.contains("scene")) index(doc_, "scene", scenes, "the document", false);
  }

 private:
  static constexpr double kHuge = 1.7976931348623157e308;
  static constexpr double kMaxInteger = 9007199254740992.0;  // 2^53: exact in a double

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw MeshError(path_ + ": " + where + ": " + what + " (glTF 2.0)");
  }

  // A top-level array of objects, each checked; its length (0 when absent).
  template <class Check>
  size_t list(const char* key, Check&& check) {
    if (!doc_.contains(key)) return 0;
    const nlohmann::json& a = doc_[key];
    if (!a.is_array()) fail(key, "must be an array");
    for (size_t i = 0; i < a.size(); ++i) {
      std::string w = std::string(key) + "[" + std::to_string(i) + "]";
      if (!a[i].is_object()) fail(w, "must be an object");
      check(a[i], w);
    }
    return a.size();
  }

  // An integer property from lo to 2^53; -1 when absent and not required.
  double integer(const nlohmann::json& o, const char* key, double lo, const std::string& w,
                 bool required) const {
    if (!o.contains(key)) {
      if (required) fail(w, std::string("needs \"") + key + "\"");
      return -1;
    }
    const nlohmann::json& v = o[key];
    double d = v.is_number() ? v.get<double>() : -1;
    if (!v.is_number() || !(d >= lo && d <= kMaxInteger) || d != std::floor(d))
      fail(w + "." + key, "must be an integer from " + std::to_string(static_cast<long>(lo)));
    return d;
  }

  // An index into an array of `count` objects.
  void index(const nlohmann::json& o, const char* key, size_t count, const std::string& w,
             bool required) const {
    double d = integer(o, key, 0, w, required);
    if (o.contains(key) && d >= static_cast<double>(count))
      fail(w + "." + key, "refers to a missing element (" + std::to_string(count) + " defined)");
  }

  void indices(const nlohmann::json& o, const char* key, size_t count, const std::string& w) const {
    if (!o.contains(key)) return;
    if (!o[key].is_array()) fail(w + "." + key, "must be an array");
    for (size_t i = 0; i < o[key].size(); ++i) {
      nlohmann::json one = {{"i", o[key][i]}};
      index(one, "i", count, w + "." + key + "[" + std::to_string(i) + "]", true);
    }
  }

  // An array of n numbers from lo to hi (n = 0: one number).
  void numbers(const nlohmann::json& o, const char* key, size_t n, const std::string& w, double lo,
               double hi) const {
    if (!o.contains(key)) return;
    const nlohmann::json& v = o[key];
    auto ok = [&](const nlohmann::json& x) {
      return x.is_number() && x.get<double>() >= lo && x.get<double>() <= hi;
    };
    bool good =
        n == 0 ? ok(v) : v.is_array() && v.size() == n && std::all_of(v.begin(), v.end(), ok);
    if (!good)
      fail(w + "." + key, n == 0 ? "must be a number in range"
                                 : "must be " + std::to_string(n) + " finite numbers in range");
  }

  const nlohmann::json& doc_;
  std::string path_;
};

// The JSON of a .glb: its first chunk, which must be JSON.
std::string glb_json(const std::string& bytes, const std::string& path) {
  auto u32 = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  if (bytes.size() < 20) throw MeshError(path + ": a .glb shorter than its header");
  uint32_t length = u32(12);
  if (u32(16) != 0x4E4F534A || length > bytes.size() - 20)
    throw MeshError(path + ": the .glb's first chunk is not JSON within the file");
  return bytes.substr(20, length);
}

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, std::string path)
      : model_(model), path_(std::move(path)) {}

  MeshFile read();

 private:
  [[noreturn]] void fail(const std::string& what) const { throw MeshError(path_ + ": " + what); }

  // The bytes of element i of an accessor, checked against its view and buffer.
  const unsigned char* element(const tinygltf::Accessor& a, size_t i, size_t size) const;
  std::vector<Vec3> vec3s(int accessor, const char* what) const;
  std::vector<uint32_t> indices(int accessor, size_t vertices) const;
  void add_primitive(const tinygltf::Primitive& p, Mesh* mesh, const std::string& where);
  Material material(const tinygltf::Material& m) const;
  Affine local(const tinygltf::Node& n, const std::string& where) const;

  const tinygltf::Model& model_;
  std::string path_;
};

const unsigned char* GltfReader::element(const tinygltf::Accessor& a, size_t i, size_t size) const {
  if (a.sparse.isSparse) fail("sparse accessors are not supported");
  if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model_.bufferViews.size())
    fail("an accessor has no buffer view");
  const tinygltf::BufferView& v = model_.bufferViews[static_cast<size_t>(a.bufferView)];
  if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= model_.buffers.size())
    fail("a buffer view refers to a missing buffer");
  const tinygltf::Buffer& b = model_.buffers[static_cast<size_t>(v.buffer)];
  int stride = a.ByteStride(v);
  if (stride <= 0) fail("an accessor has an invalid stride");
  if (static_cast<size_t>(stride) < size)
    fail("a buffer view's byteStride is smaller than its accessor's element");
  // Every sum and product checked: offsets are at most 2^53 (GltfSchema), but
  // an element index times a stride is not.
  size_t start = 0, end = 0, view_end = 0;
  if (__builtin_mul_overflow(i, static_cast<size_t>(stride), &start) ||
      __builtin_add_overflow(start, a.byteOffset, &start) ||
      __builtin_add_overflow(start, size, &end) || end > v.byteLength ||
      __builtin_add_overflow(v.byteOffset, v.byteLength, &view_end) || view_end > b.data.size())
    fail("an accessor reaches past the end of its buffer");
  return b.data.data() + v.byteOffset + start;
}

std::vector<Vec3> GltfReader::vec3s(int index, const char* what) const {
  if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
    fail(std::string(what) + " refers to a missing accessor");
  const tinygltf::Accessor& a = model_.accessors[static_cast<size_t>(index)];
  if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    fail(std::string(what) + " must be float VEC3 (quantised attributes are not supported)");
  if (a.count > 0) element(a, a.count - 1, 12);  // the whole range, before allocating
  std::vector<Vec3> out(a.count);
  for (size_t i = 0; i < a.count; ++i) {
    float f[3];
    std::memcpy(f, element(a, i, sizeof f), sizeof f);
    out[i] = {f[0], f[1], f[2]};
  }
  return out;
}

std::vector<uint32_t> GltfReader::indices(int index, size_t vertices) const {
  std::vector<uint32_t> out;
  if (index < 0) {  // not indexed: vertices in order
    for (size_t i = 0; i < vertices; ++i) out.push_back(static_cast<uint32_t>(i));
    return out;
  }
  if (static_cast<size_t>(index) >= model_.accessors.size())
    fail("primitive indices refer to a missing accessor");
  const tinygltf::Accessor& a = model_.accessors[static_cast<size_t>(index)];
  if (a.type != TINYGLTF_TYPE_SCALAR) fail("primitive indices must be scalars");
  for (size_t i = 0; i < a.count; ++i) {
    uint32_t v = 0;
    switch (a.componentType) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        v = *element(a, i, 1);
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t s;
        std::memcpy(&s, element(a, i, 2), 2);
        v = s;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        std::memcpy(&v, element(a, i, 4), 4);
        break;
      default:
        fail("primitive indices must be unsigned byte, short or int");
    }
    if (v >= vertices)
      fail("index " + std::to_string(v) + " is out of range (" + std::to_string(vertices) +
           " vertices)");
    out.push_back(v);
  }
  return out;
}

void GltfReader::add_primitive(const tinygltf::Primitive& p, Mesh* mesh, const std::string& where) {
  int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    return;  // points and lines have no area
  auto pos = p.attributes.find("POSITION");
  if (pos == p.attributes.end()) fail(where + " has no POSITION attribute");
  std::vector<Vec3> positions = vec3s(pos->second, (where + " POSITION").c_str());
  std::vector<Vec3> normals;
  if (auto n = p.attributes.find("NORMAL"); n != p.attributes.end()) {
    normals = vec3s(n->second, (where + " NORMAL").c_str());
    if (normals.size() != positions.size()) fail(where + " has more or fewer normals than points");
  }
  std::vector<uint32_t> idx = indices(p.indices, positions.size());
  uint32_t base = static_cast<uint32_t>(mesh->positions.size());
  uint32_t nbase = static_cast<uint32_t>(mesh->normals.size());
  mesh->positions.insert(mesh->positions.end(), positions.begin(), positions.end());
  mesh->normals.insert(mesh->normals.end(), normals.begin(), normals.end());
  uint32_t mat = p.material >= 0 ? static_cast<uint32_t>(p.material) : kNoIndex;
  auto triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
    mesh->face_sizes.push_back(3);
    for (uint32_t v : {a, b, c}) {
      mesh->corners.push_back(base + v);
      mesh->corner_normals.push_back(normals.empty() ? kNoIndex : nbase + v);
    }
    mesh->face_materials.push_back(mat);
  };
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (idx.size() % 3 != 0) fail(where + ": the index count is not a multiple of 3");
    for (size_t i = 0; i + 2 < idx.size(); i += 3) triangle(idx[i], idx[i + 1], idx[i + 2]);
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < idx.size(); ++i)
      i % 2 == 0 ? triangle(idx[i], idx[i + 1], idx[i + 2])
                 : triangle(idx[i + 1], idx[i], idx[i + 2]);
  } else {
    for (size_t i = 1; i + 1 < idx.size(); ++i) triangle(idx[0], idx[i], idx[i + 1]);
  }
}

double extension_number(const tinygltf::Material& m, const char* ext, const char* key,
                        double fallback) {
  auto it = m.extensions.find(ext);
  if (it == m.extensions.end() || !it->second.Has(key)) return fallback;
  const tinygltf::Value& v = it->second.Get(key);
  return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

Material GltfReader::material(const tinygltf::Material& m) const {
  // Metallic-roughness mapped onto Whitted's terms: metals reflect, rough
  // surfaces have broad dim highlights.
  const auto& pbr = m.pbrMetallicRoughness;
  std::vector<double> base = pbr.baseColorFactor;
  if (base.size() != 4) base = {1, 1, 1, 1};
  double metal = std::clamp(pbr.metallicFactor, 0.0, 1.0);
  double rough = std::clamp(pbr.roughnessFactor, 0.0, 1.0);
  Material out;
  out.name = m.name;
  out.diffuse = Color{base[0], base[1], base[2]} * (1 - 0.9 * metal);
  out.specular = 0.04 + 0.5 * (1 - rough);
  double alpha = std::max(rough * rough, 1e-3);
  out.shininess = std::clamp(2 / (alpha * alpha) - 2, 1.0, 10000.0);
  out.reflect = metal * (1 - rough);
  out.transmit = extension_number(m, "KHR_materials_transmission", "transmissionFactor", 0);
  if (m.alphaMode == "BLEND") out.transmit = std::max(out.transmit, 1 - base[3]);
  out.transmit = std::clamp(out.transmit, 0.0, 1.0);
  out.ior = extension_number(m, "KHR_materials_ior", "ior", out.ior);
  if (!(out.ior > 0) || !std::isfinite(out.ior)) out.ior = 1.5;
  for (double* v : {&out.diffuse.x, &out.diffuse.y, &out.diffuse.z})
    if (!std::isfinite(*v)) *v = 0.8;
  return out;
}

Affine GltfReader::local(const tinygltf::Node& n, const std::string& where) const {
  Affine a;
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail(where + ": a matrix needs 16 numbers");
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) a.m[r][c] = n.matrix[static_cast<size_t>(c * 4 + r)];
    return a;
  }
  Vec3 t, s{1, 1, 1};
  double q[4] = {0, 0, 0, 1};  // x, y, z, w
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) fail(where + ": a translation needs 3 numbers");
    t = {n.translation[0], n.translation[1], n.translation[2]};
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) fail(where + ": a scale needs 3 numbers");
    s = {n.scale[0], n.scale[1], n.scale[2]};
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) fail(where + ": a rotation needs 4 numbers");
    double len = std::sqrt(n.rotation[0] * n.rotation[0] + n.rotation[1] * n.rotation[1] +
                           n.rotation[2] * n.rotation[2] + n.rotation[3] * n.rotation[3]);
    if (!(len > 0) || !std::isfinite(len)) fail(where + ": the rotation is not a quaternion");
    for (int i = 0; i < 4; ++i) q[i] = n.rotation[static_cast<size_t>(i)] / len;
  }
  double x = q[0], y = q[1], z = q[2], w = q[3];
  double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                    {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                    {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
  for (int i = 0; i < 3; ++i) a.m[i] = {r[i][0] * s.x, r[i][1] * s.y, r[i][2] * s.z, t[i]};
  return a;
}

MeshFile GltfReader::read() {
  MeshFile file;
  for (const auto& m : model_.materials) file.materials.push_back(material(m));
  for (size_t i = 0; i < model_.meshes.size(); ++i) {
    Mesh mesh;
    mesh.name = model_.meshes[i].name;
    for (size_t p = 0; p < model_.meshes[i].primitives.size(); ++p) {
      const auto& prim = model_.meshes[i].primitives[p];
      if (prim.material >= static_cast<int>(file.materials.size()))
        fail("mesh " + std::to_string(i) + " refers to a missing material");
      add_primitive(prim, &mesh, "mesh " + std::to_string(i) + " primitive " + std::to_string(p));
    }
    file.meshes.push_back(std::move(mesh));
  }
  for (size_t i = 0; i < model_.nodes.size(); ++i) {
    const tinygltf::Node& n = model_.nodes[i];
    MeshNode node;
    node.name = n.name;
    node.local = local(n, "node " + std::to_string(i));
    if (n.mesh >= 0) node.mesh = static_cast<uint32_t>(n.mesh);
    for (int c : n.children) {
      if (c < 0) fail("node " + std::to_string(i) + " has a negative child index");
      node.children.push_back(static_cast<uint32_t>(c));
    }
    file.nodes.push_back(std::move(node));
  }
  if (!model_.scenes.empty()) {
    int s = model_.defaultScene >= 0 ? model_.defaultScene : 0;
    if (static_cast<size_t>(s) >= model_.scenes.size()) fail("the default scene is missing");
    for (int r : model_.scenes[static_cast<size_t>(s)].nodes) {
      if (r < 0) fail("a scene has a negative node index");
      file.roots.push_back(static_cast<uint32_t>(r));
    }
  } else {
    // No scene: every node that is no one's child is shown.
    std::vector<char> child(file.nodes.size(), 0);
    for (const MeshNode& n : file.nodes)
      for (uint32_t c : n.children)
        if (c < child.size()) child[c] = 1;
    for (size_t i = 0; i < file.nodes.size(); ++i)
      if (!child[i]) file.roots.push_back(static_cast<uint32_t>(i));
  }
  validate_mesh_file(file, path_);
  size_t faces = 0;
  for (const Mesh& m : file.meshes) faces += m.face_count();
  if (faces == 0) fail("the file has no triangles");
  return file;
}

// Textures are not used: skip decoding them (and fail on none of them).
bool ignore_image(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                  const unsigned char*, int, void*) {
  return true;
}

// Buffers a .gltf names are read as every file a scene names is.
bool read_buffer(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                 void*) {
  try {
    std::string bytes = read_regular_file(path, limits::kImportFileBytes, "the buffer");
    out->assign(bytes.begin(), bytes.end());
    return true;
  } catch (const std::runtime_error& e) {
    *err += e.what();
    return false;
  }
}

bool file_exists(const std::string& path, void*) {
  try {
    check_regular_file(path, limits::kImportFileBytes, "the buffer");
    return true;
  } catch (const std::runtime_error&) {
    return false;
  }
}

std::string same_path(const std::string& path, void*) {
  return path;
}

}  // namespace

MeshFile read_gltf(const std::string& path) {
  std::string bytes;
  try {
    bytes = read_regular_file(path, limits::kImportFileBytes, "the mesh file");
  } catch (const std::runtime_error& e) {
    throw MeshError(e.what());
  }
  return read_gltf_bytes(bytes, path);
}

MeshFile read_gltf_bytes(const std::string& bytes, const std::string& path) {
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    throw MeshError(path + ": larger than tinygltf reads");
  bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  nlohmann::json doc = nlohmann::json::parse(binary ? glb_json(bytes, path) : bytes, nullptr,
                                             /*allow_exceptions=*/false);
  if (doc.is_discarded()) throw MeshError(path + ": malformed JSON");
  GltfSchema(doc, path).check();

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(ignore_image, nullptr);
  loader.SetFsCallbacks({file_exists, same_path, read_buffer, nullptr, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  auto length = static_cast<unsigned int>(bytes.size());
  bool ok =
      binary
          ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                        reinterpret_cast<const unsigned char*>(bytes.data()),
                                        length, folder_of(path))
          : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), length, folder_of(path));
  if (!ok || !err.empty()) {
    std::string msg = err.empty() ? "cannot parse the glTF file" : err;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
    throw MeshError(path + ": " + msg.substr(0, msg.find('\n')));
  }
  return GltfReader(model, path).read();
}

}  // namespace boxwood
