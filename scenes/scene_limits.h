// Every bound on what a scene file, or a file it names, can make large: the
// values scenes/README.md ("Limits") lists. Each keeps one input's work and
// memory finite, and the tracer's recursion (core/trace.h, kMaxDepth levels)
// well inside a thread's stack. Going past one is a one-line error naming
// the place and the limit.
#pragma once
#include <cstdint>

namespace boxwood::limits {

// A scene document, and any file it names (.bpt, OBJ and its .mtl, glTF and
// its buffers): regular files only, of at most these sizes.
constexpr uint64_t kSceneFileBytes = uint64_t{256} << 20;
constexpr uint64_t kImportFileBytes = uint64_t{1} << 30;

// JSON nesting (arrays and objects inside one another), the keys of any one
// object (materials, definitions, views, ...) and the entries of any one array
// (a group's children, the root, ...). The parser checks them as it goes,
// before anything is built. An object's keys are few because the parser keeps
// them in the file's order, and so checks each new key against all before it.
constexpr int kJsonDepth = 512;
constexpr int kJsonObjectKeys = 10000;
constexpr int kJsonArrayEntries = 65536;

// Definitions inside one another, inline or through references: the scene's
// share of the tracer's kMaxDepth (1000) levels, leaving the rest to what the
// definitions generate (mesh hierarchies, patch subdivision, trees, cities).
constexpr int kNesting = 256;

constexpr int kDefinitions = kJsonObjectKeys;
constexpr int kMaterials = 10000;  // the scene's and those its mesh files bring
constexpr int kLights = 256;       // each costs a shadow ray per shaded point
constexpr int kViews = 1024;

// Corners of one polygon: a scene's `polygon` or a mesh file's face (the
// convexity check and ear clipping cost the square of it).
constexpr int kPolygonPoints = 256;

// How far from the origin the scene may reach, in its units. The renderer
// works in double precision in frames centred on each box, but a box holding
// both the origin's objects and one very far away is centred between them, and
// rays carried through it lose the near objects' precision (a translation of
// 1e39 hid every other object; one at 1e12 blurred a 1 mm detail near the
// origin over a thousand pixels). Such scenes are refused, not rendered wrong.
constexpr double kRange = 1e9;

// Patches in one .bpt file.
constexpr int kPatches = 1000000;

// Colours (lights, diffuse, background, ambient): components from 0 to
// kColor, which is also the largest Phong exponent; material coefficients
// (ambient, specular, reflect, transmit) and ior at most kCoefficient. Within
// them no product of a path's terms overflows a double: a light colour of 1e39
// used to render +Inf pixels.
constexpr double kColor = 1e6;
constexpr double kCoefficient = 1000;

}  // namespace boxwood::limits
