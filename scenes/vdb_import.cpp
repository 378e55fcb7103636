// The one translation unit that includes OpenVDB (its headers are heavy).
#include "scenes/vdb_import.h"

#include "core/vdb_fog.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetPlatonic.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace boxwood {

namespace {

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

[[noreturn]] void bad(const std::string& msg) {
  throw std::invalid_argument(msg);
}

// A dodecahedron and a sphere, joined, with a spherical bite taken out: a
// level set with edges, corners, concave parts and a hole in it.
openvdb::FloatGrid::Ptr builtin_level_set(double voxel) {
  init_openvdb();
  if (!(voxel >= 0.002 && voxel <= 0.5)) bad("builtin:vdb: voxel must be from 0.002 to 0.5");
  float v = static_cast<float>(voxel);
  constexpr float kHalfWidth = 3;
  auto shape = openvdb::tools::createLevelSetDodecahedron<openvdb::FloatGrid>(
      1.6f, openvdb::Vec3f(0, 0, 0), v, kHalfWidth);
  auto ball = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
      0.55f, openvdb::Vec3f(0.95f, -0.8f, 0.45f), v, kHalfWidth);
  auto bite = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
      0.45f, openvdb::Vec3f(-0.6f, -0.5f, 0.35f), v, kHalfWidth);
  openvdb::tools::csgUnion(*shape, *ball);
  openvdb::tools::csgDifference(*shape, *bite);
  shape->setName("surface");
  shape->setGridClass(openvdb::GRID_LEVEL_SET);
  return shape;
}

std::string list(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s.empty() ? "none" : s;
}

// Checks the magic number before OpenVDB sees the file, so that a file of
// another kind says so rather than failing somewhere inside the reader.
void check_vdb_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad(path + ": cannot open the file");
  unsigned char m[4] = {};
  in.read(reinterpret_cast<char*>(m), 4);
  uint32_t magic = m[0] | m[1] << 8 | m[2] << 16 | static_cast<uint32_t>(m[3]) << 24;
  if (!in || magic != static_cast<uint32_t>(openvdb::OPENVDB_MAGIC)) bad(path + ": not a VDB file");
}

// builtin:vdb's shape as a density grid: 1 deep inside, falling to 0 across
// the narrow band outside it.
openvdb::FloatGrid::Ptr builtin_fog(double voxel) {
  openvdb::FloatGrid::Ptr g = builtin_level_set(voxel);
  openvdb::tools::sdfToFogVolume(*g);
  g->setName("density");
  return g;
}

openvdb::GridBase::Ptr read_grid(const VdbDefinition& def) {
  if (def.file == "builtin:vdb") return builtin_level_set(def.voxel);
  if (def.file == "builtin:fog") return builtin_fog(def.voxel);
  init_openvdb();
  check_vdb_file(def.file);
  try {
    openvdb::io::File file(def.file);
    file.open(false);  // no delayed loading: the file is read once
    std::vector<std::string> names;
    for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
    std::string name = def.grid;
    if (name.empty()) {
      if (names.size() != 1) bad(def.file + ": name a \"grid\" (the file has " + list(names) + ")");
      name = names[0];
    }
    if (!file.hasGrid(name))
      bad(def.file + ": no grid named '" + name + "' (the file has " + list(names) + ")");
    openvdb::GridBase::Ptr g = file.readGrid(name);
    file.close();
    return g;
  } catch (const openvdb::Exception& e) {
    bad(def.file + ": " + e.what());
  }
}

// index space → the grid's world frame.
Affine index_to_world(const openvdb::GridBase& g, const std::string& where) {
  const openvdb::math::Transform& t = g.transform();
  if (!t.isLinear()) bad(where + ": the grid's transform is not affine (" + t.mapType() + ")");
  // OpenVDB multiplies row vectors (p·M); ours are columns.
  openvdb::Mat4d m = t.baseMap()->getAffineMap()->getConstMat4();
  Affine a;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a.m[r][c] = m(c, r);
    a.m[r][3] = m(3, r);
  }
  if (!a.is_finite() || !a.inverse()) bad(where + ": the grid's transform is singular");
  return a;
}

template <class GridT>
class Mirror {
 public:
  Mirror(GraphBuilder& b, const GridT& grid, const VdbDefinition& def)
      : builder_(b), acc_(grid.getConstAccessor()), def_(def) {}

  // The part for a node of the tree and all below it in index space; nullopt
  // when nothing below it holds surface.
  template <class NodeT>
  std::optional<Part> node(const NodeT& n) {
    if constexpr (NodeT::LEVEL == 0) {
      return leaf(n);
    } else {
      std::vector<Slot> kids;
      for (auto it = n.cbeginChildOn(); it; ++it)
        if (auto p = node(*it)) {
          openvdb::Coord c;
          NodeT::offsetToLocalCoord(it.pos(), c);
          kids.push_back({{c.x(), c.y(), c.z()}, *p});
        }
      if (kids.empty()) return std::nullopt;
      return octree(kids, 1 << NodeT::LOG2DIM);
    }
  }

  std::optional<Part> root(const typename GridT::TreeType::RootNodeType& r) {
    std::vector<Placed> kids;
    for (auto it = r.cbeginChildOn(); it; ++it)
      if (auto p = node(*it)) {
        // A top-level node is finished: a streaming build may write it out.
        builder_.checkpoint(*p);
        kids.push_back({*p, {}});
      }
    if (kids.empty()) return std::nullopt;
    return builder_.group(kids);
  }

 private:
  struct Slot {
    std::array<int, 3> at;  // in the node's table of children
    Part part;
  };

  // An internal node has up to 16³ or 32³ children: grouped by octants of its
  // table (`dim` slots a side), recursively, so a ray tests a few boxes per
  // level instead of every child. The node's own box is the top group's.
  Part octree(std::span<const Slot> kids, int dim) {
    if (kids.size() <= 8 || dim <= 2) {
      std::vector<Placed> placed;
      for (const Slot& k : kids) placed.push_back({k.part, {}});
      return builder_.group(placed);
    }
    int half = dim / 2;
    std::array<std::vector<Slot>, 8> oct;
    for (const Slot& k : kids) {
      int o = (k.at[0] >= half) * 4 + (k.at[1] >= half) * 2 + (k.at[2] >= half);
      Slot local = k;
      for (int a = 0; a < 3; ++a) local.at[a] %= half;
      oct[o].push_back(local);
    }
    std::vector<Placed> placed;
    for (const auto& o : oct)
      if (!o.empty()) placed.push_back({o.size() == 1 ? o[0].part : octree(o, half), {}});
    return builder_.group(placed);
  }

  template <class LeafT>
  std::optional<Part> leaf(const LeafT& l) {
    VdbLeafSamples s;
    openvdb::Coord o = l.origin();
    s.origin = {o.x(), o.y(), o.z()};
    for (int x = 0; x < kVdbSamples; ++x)
      for (int y = 0; y < kVdbSamples; ++y)
        for (int z = 0; z < kVdbSamples; ++z)
          s.at(x, y, z) = static_cast<float>(acc_.getValue(o.offsetBy(x, y, z)));
    if (def_.fog) return add_vdb_fog_brick(builder_, s, def_.material);
    return add_vdb_leaf(builder_, s, def_.accuracy, def_.material);
  }

  GraphBuilder& builder_;
  typename GridT::ConstAccessor acc_;
  const VdbDefinition& def_;
};

template <class GridT>
std::optional<Part> mirror(GraphBuilder& b, const GridT& grid, const VdbDefinition& def) {
  Mirror<GridT> m(b, grid, def);
  return m.root(grid.tree().root());
}

}  // namespace

Part add_vdb(GraphBuilder& builder, const VdbDefinition& def) {
  openvdb::GridBase::Ptr g = read_grid(def);
  std::string where = def.file + ": grid '" + g->getName() + "'";
  const char* what = def.fog ? "a fog volume" : "a level set";
  if (!def.fog && g->getGridClass() == openvdb::GRID_FOG_VOLUME)
    bad(where + " is a fog volume, not a level set (give it \"fog\": true)");
  if (def.fog && g->getGridClass() == openvdb::GRID_LEVEL_SET)
    bad(where + " is a level set, not a fog volume");
  if (g->getGridClass() == openvdb::GRID_STAGGERED) bad(where + " is a staggered grid");
  Affine place = index_to_world(*g, where);
  register_vdb_expander();
  std::optional<Part> top;
  auto build = [&](auto& grid) {
    // A fog's constant tiles hold density too: make them leaves.
    if (def.fog) grid.tree().voxelizeActiveTiles();
    top = mirror(builder, grid, def);
  };
  if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g))
    build(*f);
  else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(g))
    build(*d);
  else
    bad(where + " has value type '" + g->valueType() + "'; " + what + " must be float or double");
  if (!top) bad(where + (def.fog ? " has no density" : " has no surface (no zero crossing)"));
  Placed placed{*top, place};
  return builder.group(std::span<const Placed>(&placed, 1));
}

Part add_vdb_level_set(GraphBuilder& builder, const VdbDefinition& def) {
  VdbDefinition d = def;
  d.fog = false;
  return add_vdb(builder, d);
}

Part add_vdb_fog(GraphBuilder& builder, const VdbDefinition& def) {
  VdbDefinition d = def;
  d.fog = true;
  return add_vdb(builder, d);
}

void write_builtin_vdb(const std::string& path, double voxel) {
  openvdb::GridPtrVec grids{builtin_level_set(voxel)};
  try {
    openvdb::io::File(path).write(grids);
  } catch (const openvdb::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace boxwood
