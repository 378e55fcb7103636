// The OpenVDB module (scenes/vdb_module.h), the one translation unit that
// includes OpenVDB (its headers are heavy, its library large): it makes the
// built-in grids with OpenVDB's tools. Files are read without it
// (scenes/vdb_file.h).
#include "scenes/vdb_module.h"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetPlatonic.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <mutex>
#include <sstream>
#include <stdexcept>
#if defined(__SANITIZE_THREAD__)
#include <tbb/global_control.h>
#endif

namespace boxwood {

namespace {

void init_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] {
#if defined(__SANITIZE_THREAD__)
    // OpenVDB's tools build trees on oneTBB tasks, and Debian's libtbb and
    // libopenvdb are not instrumented: ThreadSanitizer cannot see the joins
    // and reported a tree as raced when this thread then wrote it out (when
    // the writer's stack had left its history, so the suppressions could not
    // match). Under TSan those tools run on the calling thread.
    static const tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
#endif
    openvdb::initialize();
  });
}

// A dodecahedron and a sphere, joined, with a spherical bite taken out: a
// level set with edges, corners, concave parts and a hole in it.
openvdb::FloatGrid::Ptr builtin_level_set(double voxel) {
  init_openvdb();
  if (!(voxel >= 0.002 && voxel <= 0.5))
    throw std::invalid_argument("builtin:vdb: voxel must be from 0.002 to 0.5");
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

// builtin:vdb's shape as a density grid: 1 deep inside (active tiles there),
// falling to 0 across the narrow band outside it.
openvdb::FloatGrid::Ptr builtin_fog(double voxel) {
  openvdb::FloatGrid::Ptr g = builtin_level_set(voxel);
  openvdb::tools::sdfToFogVolume(*g);
  g->setName("density");
  return g;
}

openvdb::GridPtrVec builtin_grids(const std::string& file, double voxel) {
  if (file == "builtin:vdb") return {builtin_level_set(voxel)};
  if (file == "builtin:fog") return {builtin_fog(voxel)};
  throw std::invalid_argument(file + ": no such built-in grid (builtin:vdb, builtin:fog)");
}

std::string builtin_bytes(const std::string& file, double voxel) {
  openvdb::GridPtrVec grids = builtin_grids(file, voxel);
  std::ostringstream os(std::ios::binary);
  openvdb::io::Stream(os).write(grids);
  return os.str();
}

void write_builtin(const std::string& path, double voxel, bool fog, int compression) {
  openvdb::GridPtrVec grids = builtin_grids(fog ? "builtin:fog" : "builtin:vdb", voxel);
  try {
    openvdb::io::File f(path);
    if (compression >= 0) f.setCompression(static_cast<uint32_t>(compression));
    f.write(grids);
  } catch (const openvdb::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace
}  // namespace boxwood

extern "C" const boxwood::VdbModule* boxwood_vdb_module() {
  static const boxwood::VdbModule m{boxwood::builtin_bytes, boxwood::write_builtin};
  return &m;
}
