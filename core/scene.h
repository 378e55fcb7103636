// A scene ready to render: the hierarchy behind a node source, its root edge
// (world → root frame), and what shading needs.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/material.h"
#include "core/node.h"

namespace boxwood {

struct View {
  std::string name;
  Vec3 eye, look, up{0, 0, 1};
  double fov = 60;  // full horizontal angle, degrees
};

// What the scene asks for; the renderer's plan (effect_plan.h) narrows it to
// what its materials and lights actually use.
struct Effects {
  bool shadows = false;
  bool reflection = false;
  bool refraction = false;
  int max_depth = 5;
  bool volumes = true;  // fog volumes (only scenes with a medium pay for them)
  // How media are marched (core/vdb_fog.h): the step in voxels where the
  // density varies, and the fraction of light under which a ray stops.
  double volume_step = 1;
  double volume_cutoff = 0.01;
};

struct NodeCounts {
  uint64_t stored = 0;              // distinct nodes
  uint64_t terminal_stored = 0;     // distinct terminal nodes
  uint64_t terminal_instanced = 0;  // terminal leaves of the unfolded tree (saturates)
  uint64_t edges = 0;
  uint64_t bytes = 0;   // memory of the distinct nodes
  int depth = 0;        // longest root→leaf path, in edges
  uint64_t merged = 0;  // nodes automatic sharing stored once instead of again (mesh import)
};

struct Scene {
  std::string name;
  std::shared_ptr<NodeSource> nodes;
  Edge root;  // world → root frame, with the root's box and summary
  std::vector<Material> materials;
  std::vector<Light> lights;
  std::vector<View> views;
  Effects effects;
  Color background{0, 0, 0};
  Color ambient{0.1, 0.1, 0.1};
  NodeCounts counts;
  uint64_t generation = 0;  // bumped by every edit of a stored scene
};

}  // namespace boxwood
