// Meshes made in code for the mesh tests: closed surfaces, triangle soups and
// their OBJ text, written to a temporary folder the test owns.
#pragma once
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scenes/icosphere.h"
#include "scenes/scene_json.h"
#include "tests/support.h"

namespace boxwood::test {

using TriMesh = TriangleMesh;

// The unit icosphere with each vertex moved radially by up to ±noise: a
// closed, irregular mesh.
inline TriMesh icosphere(int levels, double noise, uint64_t seed) {
  TriMesh m = boxwood::icosphere(levels);
  Rng rng(seed);
  for (Vec3& p : m.v) p = p * (1 + rng.uniform(-noise, noise));
  return m;
}

// `n` triangles of random size and orientation scattered in a cube of side 2.
inline TriMesh soup(int n, uint64_t seed) {
  Rng rng(seed);
  TriMesh m;
  for (int i = 0; i < n; ++i) {
    Vec3 c = rng.in_box({-1, -1, -1}, {1, 1, 1});
    double size = 0.02 * std::pow(10.0, rng.uniform(0, 1.3));
    for (int k = 0; k < 3; ++k) m.v.push_back(c + rng.unit_vector() * size);
    uint32_t b = static_cast<uint32_t>(3 * i);
    m.f.push_back({b, b + 1, b + 2});
  }
  return m;
}

// Möller–Trumbore in double on a file's own triangle: an answer that shares
// nothing with the box representation (kInfinity: no hit).
inline double triangle_t(const Ray& r, Vec3 a, Vec3 b, Vec3 c) {
  Vec3 e1 = b - a, e2 = c - a, p = cross(r.d, e2);
  double det = dot(e1, p);
  if (det == 0) return kInfinity;
  Vec3 s = r.o - a;
  double u = dot(s, p) / det;
  Vec3 q = cross(s, e1);
  double v = dot(r.d, q) / det, t = dot(e2, q) / det;
  return u >= 0 && v >= 0 && u + v <= 1 && t > 0 ? t : kInfinity;
}

// The mesh as OBJ text; `decimals` < 0 writes every coordinate exactly.
inline std::string obj_text(const TriMesh& m, int decimals = -1) {
  std::string s;
  char line[160];
  for (Vec3 p : m.v) {
    if (decimals < 0)
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x, p.y, p.z);
    else
      std::snprintf(line, sizeof line, "v %.*f %.*f %.*f\n", decimals, p.x, decimals, p.y, decimals,
                    p.z);
    s += line;
  }
  for (auto f : m.f) {
    std::snprintf(line, sizeof line, "f %u %u %u\n", f[0] + 1, f[1] + 1, f[2] + 1);
    s += line;
  }
  return s;
}

// A folder of this test process, emptied when the process ends.
inline const std::filesystem::path& temp_dir() {
  static struct Dir {
    std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("boxwood_mesh_" + std::to_string(::getpid()));
    Dir() { std::filesystem::create_directories(path); }
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  } dir;
  return dir.path;
}

inline std::string write_file(const std::string& name, const std::string& text) {
  std::filesystem::path p = temp_dir() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// A scene of one mesh definition `def` (a JSON object's members after
// "type": "mesh"), placed by the JSON transform list `transform`.
inline Scene mesh_scene(const std::string& def, const std::string& transform = "[]") {
  std::string text = R"({"definitions": {"m": {"type": "mesh", )" + def +
                     R"(}}, "root": [{"ref": "m", "transform": )" + transform + "}]}";
  return load_scene_text(text, "test.json", temp_dir().string());
}

}  // namespace boxwood::test
