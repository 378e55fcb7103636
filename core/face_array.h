// A face array: a mesh leaf's flat faces (triangles and convex polygons) in one
// terminal record, the way a VDB leaf's cells are one cell array. Each face is
// still the paper's flat box in its own frame, cut by its extra bounds (figure
// 7); what goes is a Node and an Edge per face: the faces' maps, rectangles
// and bounds sit in structure-of-arrays blocks of four.
//
// A ray in the array's frame meets face i where the face's map carries it into
// the face's frame and the flat-box test (flat_box_hit, core/terminal.h) meets
// the face there, exactly as a face node under an edge would be met. Face i is
// surface extend_path(path, i), as the i-th child of the node was.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/box.h"

namespace boxwood {

// Interpolated vertex normals on a flat face: n(u, v) = n0 + u·gu + v·gv in
// the face's coordinates, held as n0, gu, gv (core/terminal.h).
constexpr size_t kNormalPlaneParams = 9;

// One face as builders give it and readers get it back.
struct Face {
  Affine to_face;         // the array's frame → the face's frame
  double hu = 0, hv = 0;  // its rectangle: |u| ≤ hu, |v| ≤ hv in the face's plane z = 0
  std::vector<HalfPlane> bounds;
  uint32_t material = 0;
  Vec3 normal{0, 0, 1};  // the data's normal in the face's frame (a normal plane's mean)
  bool has_plane = false;
  std::array<double, kNormalPlaneParams> plane{};
};

// How far rounding its faces to single precision may move an edge, at most,
// in an array whose box has half-size `half` (the faces lie in the box, so
// their maps and bounds are of its size): about 8 float roundings of |half|,
// doubled. GraphBuilder::face_array widens each face by it, so neighbours
// still meet without a crack, and boxes above faces are padded by a few
// times it (scenes/auto_hierarchy.cpp) so they still hold the widened faces.
inline double face_reach(Vec3 half) {
  return length(half) * 0x1p-20;
}

constexpr int kFaceLanes = 4;
constexpr int kInlineBounds = 2;  // a triangle's: more go to a side list

// Four faces; lane k is face 4·b + k. A bound slot a face does not use holds
// 0·u + 0·v ≤ 0, which every point meets. The numbers are single precision
// (a face's data is what its floats say: push_back rounds it) and every test
// reads them into doubles and computes in double, so the scalar and AVX2
// paths still give the same bits; 80 bytes a face instead of 168.
struct alignas(32) FaceBlock {
  float m[3][4][kFaceLanes];  // the maps, row-major 3×4
  float hu[kFaceLanes], hv[kFaceLanes];
  float bound[kInlineBounds][3][kFaceLanes];  // a, b, c of the first two bounds
};

class FaceArray {
 public:
  FaceArray() = default;
  FaceArray(const FaceArray& o);
  FaceArray& operator=(const FaceArray& o);
  FaceArray(FaceArray&&) noexcept = default;
  FaceArray& operator=(FaceArray&&) noexcept = default;
  ~FaceArray() = default;

  size_t size() const { return s_ ? s_->size : 0; }
  bool empty() const { return size() == 0; }
  Face operator[](size_t i) const;
  // Adds the face with its numbers rounded to single precision (to nearest).
  void push_back(const Face& f);
  void reserve(size_t n);

  // Face i's parts.
  Affine to_face(size_t i) const;
  uint32_t material(size_t i) const {
    return s_->extra && !s_->extra->materials.empty() ? s_->extra->materials[i] : s_->material;
  }
  Vec3 normal(size_t i) const;          // the data's normal, in the face's frame
  const double* plane(size_t i) const;  // its normal plane, or null
  // Every bound of face i (the inline ones first), into `out`; returns how many.
  size_t bounds(size_t i, HalfPlane* out, size_t capacity) const;
  size_t bound_count(size_t i) const;
  double hu(size_t i) const { return block(i).hu[i % kFaceLanes]; }
  double hv(size_t i) const { return block(i).hv[i % kFaceLanes]; }

  // Whether some face has bounds past the inline ones, and face i's.
  bool has_more_bounds() const { return s_ && s_->extra && !s_->extra->more_begin.empty(); }
  std::span<const HalfPlane> more_bounds(size_t i) const {
    if (!has_more_bounds()) return {};
    const Extra& e = *s_->extra;
    return {e.more.data() + e.more_begin[i], e.more_begin[i + 1] - e.more_begin[i]};
  }

  size_t block_count() const { return s_ ? s_->blocks.size() : 0; }
  const FaceBlock& block_at(size_t b) const { return s_->blocks[b]; }
  // Faces in block b, 1..4.
  uint32_t lanes(size_t b) const {
    return static_cast<uint32_t>(std::min<size_t>(kFaceLanes, s_->size - b * kFaceLanes));
  }

  // Heap bytes held (for a working set's budget).
  size_t bytes() const;

 private:
  // What few faces have: bounds past the inline ones, a normal other than +z
  // or a normal plane, a material other than the first face's. Kept only once
  // some face needs them, outside the storage every array has.
  struct Shading {
    Vec3 normal{0, 0, 1};
    bool has_plane = false;
    std::array<double, kNormalPlaneParams> plane{};
  };
  struct Extra {
    std::vector<uint32_t> more_begin;  // face i's further bounds: [more_begin[i], more_begin[i+1])
    std::vector<HalfPlane> more;
    std::vector<Shading> shading;     // empty, or one per face
    std::vector<uint32_t> materials;  // empty, or one per face
  };
  struct Storage {
    std::vector<FaceBlock> blocks;
    std::unique_ptr<Extra> extra;
    uint32_t size = 0;
    uint32_t material = 0;  // every face's, unless extra->materials says otherwise
    Storage() = default;
    Storage(const Storage& o)
        : blocks(o.blocks),
          extra(o.extra ? std::make_unique<Extra>(*o.extra) : nullptr),
          size(o.size),
          material(o.material) {}
  };
  const FaceBlock& block(size_t i) const { return s_->blocks[i / kFaceLanes]; }
  Extra& extra();
  std::unique_ptr<Storage> s_;
};

// Empty when every face is well formed (finite, non-singular map; finite
// rectangle and bounds, each bound a line; finite normals), else why not.
std::string check_faces(const FaceArray& fa);

// The nearest face the ray (in the array's frame) meets within [tmin, tmax],
// skipping the surface `exclude`: each face tried in turn against the best so
// far, so of faces met at one t the first wins.
bool nearest_face(const FaceArray& fa, const Ray& r, double tmin, double tmax, uint64_t path,
                  uint64_t exclude, double* t, uint32_t* face);
// Which faces of block b the ray meets within [tmin, tmax]: bit k for face
// 4·b + k, its t in t[k]. Two paths give the same bits: the scalar one (the
// flat-box test face by face) and an AVX2 one testing the block's four faces
// at once (only when simd_available()); face_block_hits picks as
// gather_children does.
int face_block_hits(const FaceArray& fa, size_t b, const Ray& r, double tmin, double tmax,
                    double t[kFaceLanes]);
int face_block_hits_scalar(const FaceArray& fa, size_t b, const Ray& r, double tmin, double tmax,
                           double t[kFaceLanes]);
int face_block_hits_avx2(const FaceArray& fa, size_t b, const Ray& r, double tmin, double tmax,
                         double t[kFaceLanes]);

// Face i alone: where the ray meets it within [tmin, tmax], or kInfinity.
double face_hit(const FaceArray& fa, size_t i, const Ray& r, double tmin, double tmax);

}  // namespace boxwood
