// The triangles of the Embree race: a large generated mesh, and a Boxwood
// scene (the city) unfolded into world triangles, or cut into prototypes and
// their instances the way a two-level Embree scene holds it.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/scene.h"
#include "scenes/icosphere.h"
#include "scenes/mesh.h"

namespace boxwood::race {

using Triangles = TriangleMesh;
void add_triangle(Triangles* t, Vec3 a, Vec3 b, Vec3 c);

// An asteroid: an icosahedron subdivided `levels` times (20·4^levels
// triangles), its vertices pushed out by fractal noise. Welded, closed.
Triangles asteroid(int levels, uint64_t seed);

// As a MeshFile of one mesh under one root, for Boxwood's mesh import.
MeshFile as_mesh_file(const Triangles& t);

// Every terminal instance of `scene` as world triangles (a flat terminal's
// polygon fanned, a point-box's six faces).
Triangles unfold(const Scene& scene);

// A two-level cut of the scene's graph: nodes used more than once and small
// enough (at most `max_terminals` terminals below) become prototypes, each
// unfolded in its own frame; the rest of the scene is world triangles.
struct Instanced {
  std::vector<Triangles> prototypes;
  struct Instance {
    uint32_t prototype;
    Affine local_to_world;
  };
  std::vector<Instance> instances;
  Triangles loose;  // triangles in no prototype, in the world
};
Instanced cut_instances(const Scene& scene, uint64_t max_terminals);

}  // namespace boxwood::race
