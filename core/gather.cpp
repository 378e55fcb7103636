#include "core/gather.h"

#include <immintrin.h>

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>

#include "core/box.h"

namespace boxwood {

namespace {

// Lane k of a block's map applied to the ray: o + shift for a block of
// translations (its direction stays), the whole affine map otherwise.
Ray lane_ray(const ChildBlocks& c, const ChildBlock& b, uint32_t k, const Ray& r) {
  if (b.linear == kNoLinear)
    return {{r.o.x + b.shift[0][k], r.o.y + b.shift[1][k], r.o.z + b.shift[2][k]}, r.d};
  const LinearBlock& l = c.linear(b);
  Affine a;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) a.m[row][col] = l.m[row][col][k];
    a.m[row][3] = b.shift[row][k];
  }
  return transform(a, r);
}

static_assert(sizeof(ChildHit) == 64 && offsetof(ChildHit, t0) == 48 &&
              offsetof(ChildHit, edge) == 56 && offsetof(ChildHit, depth) == 60);

// A pierced child written by four 16-byte stores, the widths at which the
// tracer's copies of a ChildHit (its sort, its pop) read it back: the entry t,
// index and depth stored apart cannot be forwarded to one such load, which
// then waits for the stores to reach the cache (a stall per pierced child,
// most of the tracer's sort in the profile of a city tile).
inline void write_hit(ChildHit* h, __m128d oxy, __m128d oz_dx, __m128d dyz, __m128d tail) {
  double* p = &h->ray.o.x;
  _mm_storeu_pd(p, oxy);
  _mm_storeu_pd(p + 2, oz_dx);
  _mm_storeu_pd(p + 4, dyz);
  _mm_storeu_pd(p + 6, tail);
}

// The entry t with the index and depth beside it, as one 16-byte value.
inline __m128d hit_tail(double t0, uint32_t edge, uint32_t depth) {
  const uint64_t tail = uint64_t{depth} << 32 | edge;
  return _mm_castsi128_pd(_mm_set_epi64x(static_cast<int64_t>(tail), std::bit_cast<int64_t>(t0)));
}

}  // namespace

void gather_children_scalar(const ChildBlocks& c, const Ray& r, double tmin, double tmax,
                            ChildStack& out, uint32_t depth) {
  ChildHit* top = out.room(c.size());
  size_t n = 0;
  for (size_t bi = 0; bi < c.block_count(); ++bi) {
    const ChildBlock& b = c.block_at(bi);
    for (uint32_t k = 0; k < b.lanes; ++k) {
      Ray cr = lane_ray(c, b, k, r);
      Interval iv;
      if (slab_test({b.half[0][k], b.half[1][k], b.half[2][k]}, cr, tmin, tmax, &iv))
        write_hit(top + n++, _mm_set_pd(cr.o.y, cr.o.x), _mm_set_pd(cr.d.x, cr.o.z),
                  _mm_set_pd(cr.d.z, cr.d.y),
                  hit_tail(iv.t0, static_cast<uint32_t>(bi * kBlockLanes + k), depth));
    }
  }
  out.grow(n);
}

namespace {

__attribute__((target("avx2"))) inline __m256d abs4(__m256d x) {
  return _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
}

// The reciprocals of a ray's direction, computed on first need, and whether
// they are finite and nonzero, so that a signed permutation of them is the
// reciprocal of the permuted direction bit for bit: a lane's L·d is ±dⱼ plus
// signed zeros, that is ±dⱼ (nonzero), and its L·(1/d) likewise ±1/dⱼ =
// 1/(±dⱼ) exactly. (A zero component would make 0·∞ = NaN in the product,
// and a zero ±dⱼ a signed zero: such a ray divides.)
struct Reciprocals {
  __m256d inv[3] = {};
  bool have = false, permute = false;
  __attribute__((target("avx2"))) void need(const Ray& r) {
    if (have) return;
    have = true;
    permute = true;
    for (int a = 0; a < 3; ++a) {
      const double v = 1.0 / r.d[a];
      inv[a] = _mm256_set1_pd(v);
      permute = permute && std::isfinite(v) && v != 0.0;
    }
  }
};

}  // namespace

// slab_test and Affine::point/vector, four children per step, operation for
// operation (separate multiplies and adds in the same order, no fused
// multiply-add; comparisons that keep the old value on NaN as the scalar `if`s
// do), so that both paths give the same bits and the image never depends on
// the CPU. A block of translations adds its shifts to the origin and uses the
// reciprocals of the parent's direction, computed once: the same bits, since
// its direction is the parent's.
__attribute__((target("avx2"))) void gather_children_avx2(const ChildBlocks& c, const Ray& r,
                                                          double tmin, double tmax, ChildStack& out,
                                                          uint32_t depth) {
  const __m256d o[3] = {_mm256_set1_pd(r.o.x), _mm256_set1_pd(r.o.y), _mm256_set1_pd(r.o.z)};
  const __m256d d[3] = {_mm256_set1_pd(r.d.x), _mm256_set1_pd(r.d.y), _mm256_set1_pd(r.d.z)};
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d g3 = _mm256_set1_pd(gamma(3)), inf = _mm256_set1_pd(kInfinity);
  const __m256d sign = _mm256_set1_pd(-0.0);
  // The parent direction's reciprocals, at the first block of translations
  // or quarter turns (a node of other rotated children needs none).
  Reciprocals pr;
  ChildHit* top = out.room(c.size());
  size_t n = 0;
  const __m256i lane_index = _mm256_setr_epi64x(0, 1, 2, 3);
  for (size_t bi = 0; bi < c.block_count(); ++bi) {
    const ChildBlock& b = c.block_at(bi);
    // Spare lanes repeat the last child; their results are dropped.
    const int spare = (0xF << b.lanes) & 0xF;
    __m256d co[3], cd[3], inv[3];
    if (b.linear == kNoLinear) {
      pr.need(r);
      for (int a = 0; a < 3; ++a) {
        co[a] = _mm256_add_pd(o[a], _mm256_load_pd(b.shift[a]));
        cd[a] = d[a];
        inv[a] = pr.inv[a];
      }
    } else {
      const LinearBlock& l = c.linear(b);
      // A block of quarter turns permutes the parent's reciprocals.
      if (b.permutations) pr.need(r);
      const bool permute = b.permutations && pr.permute;
      for (int a = 0; a < 3; ++a) {
        __m256d m0 = _mm256_load_pd(l.m[a][0]), m1 = _mm256_load_pd(l.m[a][1]),
                m2 = _mm256_load_pd(l.m[a][2]), m3 = _mm256_load_pd(b.shift[a]);
        co[a] = _mm256_add_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, o[0]), _mm256_mul_pd(m1, o[1])),
                          _mm256_mul_pd(m2, o[2])),
            m3);
        cd[a] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, d[0]), _mm256_mul_pd(m1, d[1])),
                              _mm256_mul_pd(m2, d[2]));
        inv[a] = permute ? _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(m0, pr.inv[0]),
                                                       _mm256_mul_pd(m1, pr.inv[1])),
                                         _mm256_mul_pd(m2, pr.inv[2]))
                         : _mm256_div_pd(one, cd[a]);
      }
    }
    // A lane parallel to a slab (a zero component of its direction) is rare:
    // only then are the parallel lanes' intervals fixed up.
    __m256d parallel[3];
    int any_parallel = 0;
    for (int a = 0; a < 3; ++a) {
      parallel[a] = _mm256_cmp_pd(cd[a], zero, _CMP_EQ_OQ);
      any_parallel |= _mm256_movemask_pd(parallel[a]);
    }
    __m256d t0 = _mm256_set1_pd(tmin), t1 = _mm256_set1_pd(tmax);
    __m256d reject = zero;
    for (int a = 0; a < 3; ++a) {
      __m256d h = _mm256_load_pd(b.half[a]);
      __m256d neg_h = _mm256_xor_pd(h, sign);
      __m256d tn = _mm256_mul_pd(_mm256_sub_pd(neg_h, co[a]), inv[a]);
      __m256d tf = _mm256_mul_pd(_mm256_sub_pd(h, co[a]), inv[a]);
      // min(x, y) is x < y ? x : y and max(x, y) is x > y ? x : y, NaN and
      // signed zeros included: the scalar swap's `tn > tf ? tf : tn`, and its
      // `if (tn > t0) t0 = tn` and `if (tf < t1) t1 = tf` below, bit for bit.
      __m256d lo = _mm256_min_pd(tf, tn), hi = _mm256_max_pd(tn, tf);
      lo = _mm256_sub_pd(lo, _mm256_mul_pd(_mm256_mul_pd(abs4(lo), two), g3));
      hi = _mm256_add_pd(hi, _mm256_mul_pd(_mm256_mul_pd(abs4(hi), two), g3));
      if (any_parallel) {
        // A parallel lane is rejected outside the slab and otherwise keeps
        // its interval as it is.
        __m256d outside = _mm256_or_pd(_mm256_cmp_pd(co[a], neg_h, _CMP_LT_OQ),
                                       _mm256_cmp_pd(co[a], h, _CMP_GT_OQ));
        reject = _mm256_or_pd(reject, _mm256_and_pd(parallel[a], outside));
        lo = _mm256_blendv_pd(lo, _mm256_xor_pd(inf, sign), parallel[a]);
        hi = _mm256_blendv_pd(hi, inf, parallel[a]);
      }
      t0 = _mm256_max_pd(lo, t0);
      t1 = _mm256_min_pd(hi, t1);
    }
    // t0 only grows and t1 only shrinks, so testing once at the end rejects
    // exactly what the scalar test's early exits reject.
    int missed =
        spare | _mm256_movemask_pd(_mm256_or_pd(reject, _mm256_cmp_pd(t0, t1, _CMP_GT_OQ)));
    if (missed == 0xF) continue;
    // The lanes as ChildHits: (o.x, o.y), (o.z, d.x), (d.y, d.z), (t0, index
    // and depth) pairs, lanes 0 and 2 in the low halves, 1 and 3 in the high.
    const __m256d tails = _mm256_castsi256_pd(_mm256_add_epi64(
        _mm256_set1_epi64x(static_cast<int64_t>(uint64_t{depth} << 32 | bi * kBlockLanes)),
        lane_index));
    const __m256d pair[2][4] = {{_mm256_unpacklo_pd(co[0], co[1]), _mm256_unpacklo_pd(co[2], cd[0]),
                                 _mm256_unpacklo_pd(cd[1], cd[2]), _mm256_unpacklo_pd(t0, tails)},
                                {_mm256_unpackhi_pd(co[0], co[1]), _mm256_unpackhi_pd(co[2], cd[0]),
                                 _mm256_unpackhi_pd(cd[1], cd[2]), _mm256_unpackhi_pd(t0, tails)}};
    for (int k = 0; k < 4; ++k) {
      if ((missed >> k) & 1) continue;
      const __m256d* q = pair[k & 1];
      if (k < 2) {
        write_hit(top + n, _mm256_castpd256_pd128(q[0]), _mm256_castpd256_pd128(q[1]),
                  _mm256_castpd256_pd128(q[2]), _mm256_castpd256_pd128(q[3]));
      } else {
        write_hit(top + n, _mm256_extractf128_pd(q[0], 1), _mm256_extractf128_pd(q[1], 1),
                  _mm256_extractf128_pd(q[2], 1), _mm256_extractf128_pd(q[3], 1));
      }
      ++n;
    }
  }
  out.grow(n);
}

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

void gather_children(const ChildBlocks& children, const Ray& r, double tmin, double tmax,
                     ChildStack& out, uint32_t depth) {
  // One child: the scalar test is as fast.
  if (children.size() >= 2 && simd_enabled()) {
    gather_children_avx2(children, r, tmin, tmax, out, depth);
  } else {
    gather_children_scalar(children, r, tmin, tmax, out, depth);
  }
}

}  // namespace boxwood
