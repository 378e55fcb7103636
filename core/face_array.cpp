#include "core/face_array.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/gather.h"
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

FaceArray::Extra& FaceArray::extra() {
  if (!s_->extra) s_->extra = std::make_unique<Extra>();
  return *s_->extra;
}

namespace {

// A half-plane's numbers as floats. Through volatile floats: g++ 12 -O3
// vectorised {float(h.a), float(h.b)} into a plain copy of the two doubles
// (seen in this function's code; the scalar c was rounded).
HalfPlane rounded(const HalfPlane& h) {
  volatile float a = static_cast<float>(h.a), b = static_cast<float>(h.b),
                 c = static_cast<float>(h.c);
  return {a, b, c};
}

}  // namespace

void FaceArray::push_back(const Face& f) {
  if (!s_) s_ = std::make_unique<Storage>();
  Storage& s = *s_;
  uint32_t k = s.size % kFaceLanes;
  if (k == 0) s.blocks.push_back(FaceBlock{});
  FaceBlock& b = s.blocks.back();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) b.m[r][c][k] = static_cast<float>(f.to_face.m[r][c]);
  b.hu[k] = static_cast<float>(f.hu);
  b.hv[k] = static_cast<float>(f.hv);
  for (int j = 0; j < kInlineBounds; ++j) {
    HalfPlane h =
        static_cast<size_t>(j) < f.bounds.size() ? f.bounds[static_cast<size_t>(j)] : HalfPlane{};
    b.bound[j][0][k] = static_cast<float>(h.a);
    b.bound[j][1][k] = static_cast<float>(h.b);
    b.bound[j][2][k] = static_cast<float>(h.c);
  }
  if (s.size == 0) s.material = f.material;
  if (f.material != s.material && (!s.extra || s.extra->materials.empty()))
    extra().materials.assign(s.size, s.material);
  if (s.extra && !s.extra->materials.empty()) s.extra->materials.push_back(f.material);

  // Further bounds: the side list exists once a face needs it.
  if (f.bounds.size() > kInlineBounds && !has_more_bounds())
    extra().more_begin.assign(s.size + 1, 0);
  if (has_more_bounds()) {
    Extra& e = *s.extra;
    for (size_t j = kInlineBounds; j < f.bounds.size(); ++j) e.more.push_back(rounded(f.bounds[j]));
    e.more_begin.push_back(static_cast<uint32_t>(e.more.size()));
  }
  bool plain = !f.has_plane && f.normal.x == 0 && f.normal.y == 0 && f.normal.z == 1;
  if (!plain || (s.extra && !s.extra->shading.empty())) {
    Extra& e = extra();
    e.shading.resize(s.size);  // the faces before, plain
    e.shading.push_back({f.normal, f.has_plane, f.plane});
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
  return !s_->extra || s_->extra->shading.empty() ? Vec3{0, 0, 1} : s_->extra->shading[i].normal;
}

const double* FaceArray::plane(size_t i) const {
  if (!s_->extra || s_->extra->shading.empty() || !s_->extra->shading[i].has_plane) return nullptr;
  return s_->extra->shading[i].plane.data();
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
  return inline_bounds(block(i), i % kFaceLanes) + more_bounds(i).size();
}

size_t FaceArray::bounds(size_t i, HalfPlane* out, size_t capacity) const {
  const FaceBlock& b = block(i);
  size_t k = i % kFaceLanes, n = 0;
  for (size_t j = 0; j < inline_bounds(b, k) && n < capacity; ++j)
    out[n++] = {b.bound[j][0][k], b.bound[j][1][k], b.bound[j][2][k]};
  for (const HalfPlane& h : more_bounds(i))
    if (n < capacity) out[n++] = h;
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
  size_t b = sizeof(Storage) + s_->blocks.capacity() * sizeof(FaceBlock);
  if (const Extra* e = s_->extra.get())
    b += sizeof(Extra) + e->more_begin.capacity() * sizeof(uint32_t) +
         e->more.capacity() * sizeof(HalfPlane) + e->shading.capacity() * sizeof(Shading) +
         e->materials.capacity() * sizeof(uint32_t);
  return b;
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

int face_block_hits_scalar(const FaceArray& fa, size_t b, const Ray& r, double tmin, double tmax,
                           double t[kFaceLanes]) {
  int mask = 0;
  for (uint32_t k = 0; k < fa.lanes(b); ++k)
    if (lane_hit(fa, b * kFaceLanes + k, r, tmin, tmax, &t[k])) mask |= 1 << k;
  return mask;
}

namespace {

__attribute__((target("avx2"))) inline __m256d abs4(__m256d x) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
}

// Four floats as four doubles (exactly, as the scalar path's conversions).
__attribute__((target("avx2"))) inline __m256d load4(const float* p) {
  return _mm256_cvtps_pd(_mm_load_ps(p));
}

}  // namespace

// transform() and flat_box_hit (flat axis z, as every face's is), four faces
// per step, operation for operation: separate multiplies and adds in the
// scalar order, no fused multiply-add, comparisons that reject NaN where the
// scalar ones do, so both paths give the same bits. The inline bounds are
// tested in the vectors (an unused slot, 0·u + 0·v ≤ 0, never rejects);
// further bounds, face by face afterwards.
__attribute__((target("avx2"))) int face_block_hits_avx2(const FaceArray& fa, size_t b,
                                                         const Ray& r, double tmin, double tmax,
                                                         double t[kFaceLanes]) {
  const FaceBlock& fb = fa.block_at(b);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
  const __m256d g4 = _mm256_set1_pd(gamma(4)), g64 = _mm256_set1_pd(gamma(64));
  const double ro[3] = {r.o.x, r.o.y, r.o.z}, rd[3] = {r.d.x, r.d.y, r.d.z};
  __m256d o[3], d[3];
  for (int row = 0; row < 3; ++row) {
    __m256d m0 = load4(fb.m[row][0]), m1 = load4(fb.m[row][1]), m2 = load4(fb.m[row][2]),
            m3 = load4(fb.m[row][3]);
    o[row] = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, _mm256_set1_pd(ro[0])),
                                                       _mm256_mul_pd(m1, _mm256_set1_pd(ro[1]))),
                                         _mm256_mul_pd(m2, _mm256_set1_pd(ro[2]))),
                           m3);
    d[row] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, _mm256_set1_pd(rd[0])),
                                         _mm256_mul_pd(m1, _mm256_set1_pd(rd[1]))),
                           _mm256_mul_pd(m2, _mm256_set1_pd(rd[2])));
  }
  // A face the ray runs parallel to is missed; else the plane's t.
  __m256d keep = _mm256_cmp_pd(d[2], zero, _CMP_NEQ_UQ);
  __m256d th = _mm256_div_pd(_mm256_xor_pd(o[2], _mm256_set1_pd(-0.0)), d[2]);
  keep = _mm256_and_pd(keep, _mm256_and_pd(_mm256_cmp_pd(th, _mm256_set1_pd(tmin), _CMP_GE_OQ),
                                           _mm256_cmp_pd(th, _mm256_set1_pd(tmax), _CMP_LE_OQ)));
  if (_mm256_movemask_pd(keep) == 0) return 0;
  __m256d tdu = _mm256_mul_pd(th, d[0]), tdv = _mm256_mul_pd(th, d[1]);
  __m256d u = _mm256_add_pd(o[0], tdu), v = _mm256_add_pd(o[1], tdv);
  // max_component: the first, replaced by a larger one in order.
  __m256d big = abs4(o[0]);
  big = _mm256_blendv_pd(big, abs4(o[1]), _mm256_cmp_pd(big, abs4(o[1]), _CMP_LT_OQ));
  big = _mm256_blendv_pd(big, abs4(o[2]), _mm256_cmp_pd(big, abs4(o[2]), _CMP_LT_OQ));
  __m256d carried = _mm256_mul_pd(big, g64);
  __m256d inv = _mm256_div_pd(one, abs4(d[2]));
  __m256d slope_u = _mm256_mul_pd(abs4(d[0]), inv), slope_v = _mm256_mul_pd(abs4(d[1]), inv);
  __m256d eu = _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(abs4(o[0]), abs4(tdu)), g4),
                             _mm256_mul_pd(carried, _mm256_add_pd(one, slope_u)));
  __m256d ev = _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(abs4(o[1]), abs4(tdv)), g4),
                             _mm256_mul_pd(carried, _mm256_add_pd(one, slope_v)));
  __m256d out = _mm256_or_pd(_mm256_cmp_pd(abs4(u), _mm256_add_pd(load4(fb.hu), eu), _CMP_GT_OQ),
                             _mm256_cmp_pd(abs4(v), _mm256_add_pd(load4(fb.hv), ev), _CMP_GT_OQ));
  for (int j = 0; j < kInlineBounds; ++j) {
    __m256d a = load4(fb.bound[j][0]), bb = load4(fb.bound[j][1]), c = load4(fb.bound[j][2]);
    __m256d au = _mm256_mul_pd(a, u), bv = _mm256_mul_pd(bb, v);
    __m256d slack = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(abs4(au), abs4(bv)), abs4(c)), g4),
                      _mm256_mul_pd(abs4(a), eu)),
        _mm256_mul_pd(abs4(bb), ev));
    out = _mm256_or_pd(out,
                       _mm256_cmp_pd(_mm256_add_pd(au, bv), _mm256_add_pd(c, slack), _CMP_GT_OQ));
  }
  int mask = _mm256_movemask_pd(_mm256_andnot_pd(out, keep)) & ((1 << fa.lanes(b)) - 1);
  if (mask == 0) return 0;
  _mm256_storeu_pd(t, th);
  if (fa.has_more_bounds()) {
    alignas(32) double lu[4], lv[4], leu[4], lev[4];
    _mm256_store_pd(lu, u);
    _mm256_store_pd(lv, v);
    _mm256_store_pd(leu, eu);
    _mm256_store_pd(lev, ev);
    for (int k = 0; k < kFaceLanes; ++k)
      if ((mask & (1 << k)) &&
          !inside_bounds(fa.more_bounds(b * kFaceLanes + static_cast<size_t>(k)), lu[k], lv[k],
                         leu[k], lev[k]))
        mask &= ~(1 << k);
  }
  return mask;
}

int face_block_hits(const FaceArray& fa, size_t b, const Ray& r, double tmin, double tmax,
                    double t[kFaceLanes]) {
  return simd_enabled() ? face_block_hits_avx2(fa, b, r, tmin, tmax, t)
                        : face_block_hits_scalar(fa, b, r, tmin, tmax, t);
}

// The first face at the least t: each block tested against the best so far
// (a face at the best t is no better), its hits taken in face order.
bool nearest_face(const FaceArray& fa, const Ray& r, double tmin, double tmax, uint64_t path,
                  uint64_t exclude, double* t, uint32_t* face) {
  double best = kInfinity;
  bool found = false;
  for (size_t b = 0; b < fa.block_count(); ++b) {
    double th[kFaceLanes];
    int mask = face_block_hits(fa, b, r, tmin, found ? best : tmax, th);
    for (int k = 0; mask != 0; ++k, mask >>= 1) {
      if (!(mask & 1) || !(th[k] < best)) continue;
      uint32_t i = static_cast<uint32_t>(b * kFaceLanes + static_cast<size_t>(k));
      if (exclude != 0 && extend_path(path, i) == exclude) continue;
      best = th[k];
      *face = i;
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
