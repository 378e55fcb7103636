#include "core/face_array.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/terminal.h"
#include "core/trace.h"

namespace boxwood {

FaceArray::FaceArray(const FaceArray& o) : s_(o.s_ ? std::make_unique<Storage>(*o.s_) : nullptr) {}

FaceArray& FaceArray::operator=(const FaceArray& o) {
  if (this != &o) s_ = o.s_ ? std::make_unique<Storage>(*o.s_) : nullptr;
  return *this;
}

void FaceArray::reserve(size_t n) {
  if (!s_) s_ = std::make_unique<Storage>();
  s_->blocks.reserve((n + kFaceLanes - 1) / kFaceLanes);
}

void FaceArray::push_back(const Face& f) {
  if (!s_) s_ = std::make_unique<Storage>();
  Storage& s = *s_;
  uint32_t k = s.size % kFaceLanes;
  if (k == 0) {
    FaceBlock b{};
    s.blocks.push_back(b);
  }
  FaceBlock& b = s.blocks.back();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) b.m[r][c][k] = f.to_face.m[r][c];
  b.hu[k] = f.hu;
  b.hv[k] = f.hv;
  for (int j = 0; j < kInlineBounds; ++j) {
    HalfPlane h =
        static_cast<size_t>(j) < f.bounds.size() ? f.bounds[static_cast<size_t>(j)] : HalfPlane{};
    b.bound[j][0][k] = h.a;
    b.bound[j][1][k] = h.b;
    b.bound[j][2][k] = h.c;
  }
  b.material[k] = f.material;
  b.lanes = k + 1;

  // Further bounds: the side list exists once a face needs it.
  if (f.bounds.size() > kInlineBounds && s.more_begin.empty()) s.more_begin.assign(s.size + 1, 0);
  if (!s.more_begin.empty()) {
    for (size_t j = kInlineBounds; j < f.bounds.size(); ++j) s.more.push_back(f.bounds[j]);
    s.more_begin.push_back(static_cast<uint32_t>(s.more.size()));
  }
  bool plain = !f.has_plane && f.normal.x == 0 && f.normal.y == 0 && f.normal.z == 1;
  if (!plain || !s.shading.empty()) {
    s.shading.resize(s.size);  // the faces before, plain
    s.shading.push_back({f.normal, f.has_plane, f.plane});
  }
  s.size++;
}

Affine FaceArray::to_face(size_t i) const {
  const FaceBlock& b = block(i);
  size_t k = i % kFaceLanes;
  Affine a;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) a.m[r][c] = b.m[r][c][k];
  return a;
}

Vec3 FaceArray::normal(size_t i) const {
  return s_->shading.empty() ? Vec3{0, 0, 1} : s_->shading[i].normal;
}

const double* FaceArray::plane(size_t i) const {
  if (s_->shading.empty() || !s_->shading[i].has_plane) return nullptr;
  return s_->shading[i].plane.data();
}

namespace {

// Inline bound slots in use: the leading ones that are not 0·u + 0·v ≤ 0.
size_t inline_bounds(const FaceBlock& b, size_t k) {
  size_t n = 0;
  while (n < kInlineBounds &&
         (b.bound[n][0][k] != 0 || b.bound[n][1][k] != 0 || b.bound[n][2][k] != 0))
    ++n;
  return n;
}

}  // namespace

size_t FaceArray::bound_count(size_t i) const {
  size_t n = inline_bounds(block(i), i % kFaceLanes);
  if (!s_->more_begin.empty()) n += s_->more_begin[i + 1] - s_->more_begin[i];
  return n;
}

size_t FaceArray::bounds(size_t i, HalfPlane* out, size_t capacity) const {
  const FaceBlock& b = block(i);
  size_t k = i % kFaceLanes, n = 0;
  for (size_t j = 0; j < inline_bounds(b, k) && n < capacity; ++j)
    out[n++] = {b.bound[j][0][k], b.bound[j][1][k], b.bound[j][2][k]};
  if (!s_->more_begin.empty())
    for (uint32_t j = s_->more_begin[i]; j < s_->more_begin[i + 1] && n < capacity; ++j)
      out[n++] = s_->more[j];
  return n;
}

Face FaceArray::operator[](size_t i) const {
  Face f;
  f.to_face = to_face(i);
  f.hu = hu(i);
  f.hv = hv(i);
  f.material = material(i);
  f.normal = normal(i);
  if (const double* p = plane(i)) {
    f.has_plane = true;
    std::copy(p, p + kNormalPlaneParams, f.plane.begin());
  }
  f.bounds.resize(bound_count(i));
  bounds(i, f.bounds.data(), f.bounds.size());
  return f;
}

size_t FaceArray::bytes() const {
  if (!s_) return 0;
  return sizeof(Storage) + s_->blocks.capacity() * sizeof(FaceBlock) +
         s_->more_begin.capacity() * sizeof(uint32_t) + s_->more.capacity() * sizeof(HalfPlane) +
         s_->shading.capacity() * sizeof(Shading);
}

std::string check_faces(const FaceArray& fa) {
  if (fa.empty()) return "a face array without faces";
  for (size_t i = 0; i < fa.size(); ++i) {
    std::string which = "face " + std::to_string(i) + " ";
    Affine a = fa.to_face(i);
    if (!a.is_finite() || !a.inverse()) return which + "has a singular or non-finite map";
    if (!(fa.hu(i) >= 0 && fa.hv(i) >= 0) || !std::isfinite(fa.hu(i)) || !std::isfinite(fa.hv(i)))
      return which + "has a bad rectangle";
    Face f = fa[i];
    for (const HalfPlane& h : f.bounds)
      if (!std::isfinite(h.a) || !std::isfinite(h.b) || !std::isfinite(h.c) ||
          (h.a == 0 && h.b == 0))
        return which + "has a bad bound";
    if (!is_finite(f.normal) || length(f.normal) == 0) return which + "has a bad normal";
    for (double q : f.plane)
      if (!std::isfinite(q)) return which + "has a bad normal plane";
  }
  return "";
}

// ---------------------------------------------------------------------------
// The search.

namespace {

// Face k of block b: the ray carried into its frame, then the flat-box test.
bool lane_hit(const FaceArray& fa, size_t i, const Ray& r, double tmin, double tmax, double* t) {
  const FaceBlock& b = fa.block_at(i / kFaceLanes);
  size_t k = i % kFaceLanes;
  Affine a;
  for (int row = 0; row < 3; ++row)
    for (int c = 0; c < 4; ++c) a.m[row][c] = b.m[row][c][k];
  HalfPlane bounds[64];
  size_t n = fa.bounds(i, bounds, 64);
  return flat_box_hit({b.hu[k], b.hv[k], 0}, {bounds, n}, transform(a, r), tmin, tmax, t);
}

}  // namespace

bool nearest_face(const FaceArray& fa, const Ray& r, double tmin, double tmax, uint64_t path,
                  uint64_t exclude, double* t, uint32_t* face) {
  bool found = false;
  double best = kInfinity;
  for (size_t i = 0; i < fa.size(); ++i) {
    if (exclude != 0 && extend_path(path, i) == exclude) continue;
    double th;
    // Each face against the best so far, as children searched in turn are.
    if (lane_hit(fa, i, r, tmin, found ? best : tmax, &th) && th < best) {
      best = th;
      *face = static_cast<uint32_t>(i);
      found = true;
    }
  }
  if (found) *t = best;
  return found;
}

double face_hit(const FaceArray& fa, size_t i, const Ray& r, double tmin, double tmax) {
  double t;
  return lane_hit(fa, i, r, tmin, tmax, &t) ? t : kInfinity;
}

}  // namespace boxwood
