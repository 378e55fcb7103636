#include "core/gather.h"

#include <immintrin.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "core/box.h"

namespace boxwood {

void gather_children_scalar(std::span<const Edge> edges, const Ray& r, double tmin, double tmax,
                            std::vector<ChildHit>& out) {
  for (uint32_t i = 0; i < edges.size(); ++i) {
    const Edge& e = edges[i];
    Ray c = transform(e.to_child, r);
    Interval iv;
    if (slab_test(e.child_half, c, tmin, tmax, &iv)) out.push_back({c, iv.t0, i});
  }
}

namespace {

__attribute__((target("avx2"))) inline __m256d abs4(__m256d x) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
}

}  // namespace

// The same member of the four edges e[0..3], one per lane (lane k is *e[k]).
#define EDGE_LANES(member) _mm256_set_pd(e[3]->member, e[2]->member, e[1]->member, e[0]->member)

// slab_test and Affine::point/vector, four children per step, operation for
// operation (separate multiplies and adds in the same order, no fused
// multiply-add; comparisons that keep the old value on NaN as the scalar `if`s
// do), so that both paths give the same bits and the image never depends on
// the CPU.
__attribute__((target("avx2"))) void gather_children_avx2(std::span<const Edge> edges, const Ray& r,
                                                          double tmin, double tmax,
                                                          std::vector<ChildHit>& out) {
  const __m256d o[3] = {_mm256_set1_pd(r.o.x), _mm256_set1_pd(r.o.y), _mm256_set1_pd(r.o.z)};
  const __m256d d[3] = {_mm256_set1_pd(r.d.x), _mm256_set1_pd(r.d.y), _mm256_set1_pd(r.d.z)};
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d g3 = _mm256_set1_pd(gamma(3)), inf = _mm256_set1_pd(kInfinity);
  const __m256d sign = _mm256_set1_pd(-0.0);
  const uint32_t n = static_cast<uint32_t>(edges.size());
  // A last step of 1–3 children fills its spare lanes with the last child
  // again and drops their results: lanes are independent, so each child's
  // bits are those of a full step.
  for (uint32_t i = 0; i < n; i += 4) {
    const Edge* e[4];
    for (uint32_t k = 0; k < 4; ++k) e[k] = &edges[std::min(i + k, n - 1)];
    const int spare = n - i >= 4 ? 0 : (0xF << (n - i)) & 0xF;
    __m256d co[3], cd[3];
    for (int a = 0; a < 3; ++a) {
      __m256d m0 = EDGE_LANES(to_child.m[a][0]);
      __m256d m1 = EDGE_LANES(to_child.m[a][1]);
      __m256d m2 = EDGE_LANES(to_child.m[a][2]);
      __m256d m3 = EDGE_LANES(to_child.m[a][3]);
      co[a] = _mm256_add_pd(
          _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, o[0]), _mm256_mul_pd(m1, o[1])),
                        _mm256_mul_pd(m2, o[2])),
          m3);
      cd[a] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, d[0]), _mm256_mul_pd(m1, d[1])),
                            _mm256_mul_pd(m2, d[2]));
    }
    __m256d t0 = _mm256_set1_pd(tmin), t1 = _mm256_set1_pd(tmax);
    __m256d reject = zero;
    for (int a = 0; a < 3; ++a) {
      __m256d h = EDGE_LANES(child_half[a]);
      __m256d neg_h = _mm256_xor_pd(h, sign);
      __m256d parallel = _mm256_cmp_pd(cd[a], zero, _CMP_EQ_OQ);
      __m256d outside = _mm256_or_pd(_mm256_cmp_pd(co[a], neg_h, _CMP_LT_OQ),
                                     _mm256_cmp_pd(co[a], h, _CMP_GT_OQ));
      reject = _mm256_or_pd(reject, _mm256_and_pd(parallel, outside));
      __m256d inv = _mm256_div_pd(one, cd[a]);
      __m256d tn = _mm256_mul_pd(_mm256_sub_pd(neg_h, co[a]), inv);
      __m256d tf = _mm256_mul_pd(_mm256_sub_pd(h, co[a]), inv);
      __m256d swap = _mm256_cmp_pd(tn, tf, _CMP_GT_OQ);
      __m256d lo = _mm256_blendv_pd(tn, tf, swap), hi = _mm256_blendv_pd(tf, tn, swap);
      lo = _mm256_sub_pd(lo, _mm256_mul_pd(_mm256_mul_pd(abs4(lo), two), g3));
      hi = _mm256_add_pd(hi, _mm256_mul_pd(_mm256_mul_pd(abs4(hi), two), g3));
      // A parallel axis leaves the interval as it is.
      lo = _mm256_blendv_pd(lo, _mm256_xor_pd(inf, sign), parallel);
      hi = _mm256_blendv_pd(hi, inf, parallel);
      t0 = _mm256_blendv_pd(t0, lo, _mm256_cmp_pd(lo, t0, _CMP_GT_OQ));
      t1 = _mm256_blendv_pd(t1, hi, _mm256_cmp_pd(hi, t1, _CMP_LT_OQ));
    }
    // t0 only grows and t1 only shrinks, so testing once at the end rejects
    // exactly what the scalar test's early exits reject.
    int missed =
        spare | _mm256_movemask_pd(_mm256_or_pd(reject, _mm256_cmp_pd(t0, t1, _CMP_GT_OQ)));
    if (missed == 0xF) continue;
    alignas(32) double lane_o[3][4], lane_d[3][4], lane_t0[4];
    for (int a = 0; a < 3; ++a) {
      _mm256_store_pd(lane_o[a], co[a]);
      _mm256_store_pd(lane_d[a], cd[a]);
    }
    _mm256_store_pd(lane_t0, t0);
    for (uint32_t k = 0; k < 4; ++k) {
      if (missed & (1 << k)) continue;
      Ray c{{lane_o[0][k], lane_o[1][k], lane_o[2][k]}, {lane_d[0][k], lane_d[1][k], lane_d[2][k]}};
      out.push_back({c, lane_t0[k], i + k});
    }
  }
}

#undef EDGE_LANES

bool simd_available() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}

bool simd_enabled() {
  static const bool on = [] {
    const char* v = std::getenv("BOXWOOD_SIMD");
    return simd_available() && !(v && std::strcmp(v, "0") == 0);
  }();
  return on;
}

void gather_children(std::span<const Edge> edges, const Ray& r, double tmin, double tmax,
                     std::vector<ChildHit>& out) {
  // One child: the scalar test is as fast.
  if (edges.size() >= 2 && simd_enabled()) {
    gather_children_avx2(edges, r, tmin, tmax, out);
  } else {
    gather_children_scalar(edges, r, tmin, tmax, out);
  }
}

}  // namespace boxwood
