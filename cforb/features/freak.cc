#include "cforb/features/freak.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// The AVX2 kernels are compiled for AVX2 by function attribute and chosen at run time, so the default
// (x86-64 baseline) build uses them on CPUs that have AVX2 and stays portable.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define CFORB_FREAK_AVX2 1
#include <immintrin.h>
#else
#define CFORB_FREAK_AVX2 0
#endif

namespace cforb {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Published FREAK geometry (Alahi et al. 2012 and the authors' reference code): radii normalised so that the
// outer ring plus its sigma is 1. Rings are spaced 1,2,3,4,5,6 units of (bigR - smallR) / 21 from the inside
// out, each field's sigma is half its ring radius, and odd rings are turned by half a step (pi / 6) so
// neighbouring rings interleave.
std::array<FreakField, FreakPattern::kNumFields> BuildUnitPattern() {
  constexpr double kBigR = 2.0 / 3.0;
  constexpr double kSmallR = 2.0 / 24.0;
  constexpr double kUnit = (kBigR - kSmallR) / 21.0;
  constexpr int kRings = 8;
  constexpr int kPointsPerRing[kRings] = {6, 6, 6, 6, 6, 6, 6, 1};
  const double radius[kRings] = {kBigR,              kBigR - 6 * kUnit,  kBigR - 11 * kUnit, kBigR - 15 * kUnit,
                                 kBigR - 18 * kUnit, kBigR - 20 * kUnit, kSmallR,            0.0};
  std::array<FreakField, FreakPattern::kNumFields> fields;
  int index = 0;
  for (int ring = 0; ring < kRings; ++ring) {
    const int n = kPointsPerRing[ring];
    // The centre field shares the innermost ring's sigma.
    const double sigma = (ring == kRings - 1 ? radius[kRings - 2] : radius[ring]) / 2.0;
    const double offset = (ring % 2) * kPi / n;
    for (int k = 0; k < n; ++k) {
      const double alpha = 2.0 * kPi * k / n + offset;
      fields[index++] = {static_cast<float>(radius[ring] * std::cos(alpha)),
                         static_cast<float>(radius[ring] * std::sin(alpha)), static_cast<float>(sigma)};
    }
  }
  return fields;
}

// The 45 symmetric orientation pairs: on each of the five outer rings, the 3 diametric pairs (k, k+3) and the
// 6 pairs two steps apart (k, k+2).
struct OrientationPair {
  int a;
  int b;
  float dx;  // unit vector from b to a (the gradient direction the intensity difference is weighted with)
  float dy;
};

std::array<OrientationPair, FreakPattern::kNumOrientationPairs> BuildOrientationPairs() {
  const auto& unit = FreakPattern::UnitPattern();
  std::array<OrientationPair, FreakPattern::kNumOrientationPairs> pairs;
  int index = 0;
  // FieldMeans's upright pass computes only the fields these pairs read.
  static_assert(5 * 6 == FreakPattern::kOrientationFields, "orientation pairs use rings 0-4 only");
  for (int ring = 0; ring < 5; ++ring) {
    const int base = 6 * ring;
    auto add = [&](int a, int b) {
      const float dx = unit[a].x - unit[b].x;
      const float dy = unit[a].y - unit[b].y;
      const float norm = std::sqrt(dx * dx + dy * dy);
      pairs[index++] = {a, b, dx / norm, dy / norm};
    };
    for (int k = 0; k < 3; ++k) add(base + k, base + k + 3);
    for (int k = 0; k < 6; ++k) add(base + k, base + (k + 2) % 6);
  }
  return pairs;
}

const std::array<OrientationPair, FreakPattern::kNumOrientationPairs>& OrientationPairs() {
  static const auto pairs = BuildOrientationPairs();
  return pairs;
}

// The orientation sum rewritten per field for the integer path: sum over pairs of (m_a - m_b) d_p equals sum over
// fields of m_i W_i with W_i = sum of d_p over the pairs where i is a, minus those where it is b. Thirty fields in
// four groups of eight lanes (the last two weights zero) instead of 45 pair differences.
struct OrientationLanes {
  static constexpr int kLanes = 32;
  float wx[kLanes] = {};
  float wy[kLanes] = {};
};

const OrientationLanes& OrientationWeights() {
  static const OrientationLanes lanes = [] {
    static_assert(FreakPattern::kOrientationFields <= OrientationLanes::kLanes, "weights fit the lanes");
    double wx[OrientationLanes::kLanes] = {}, wy[OrientationLanes::kLanes] = {};
    for (const OrientationPair& pair : OrientationPairs()) {
      wx[pair.a] += pair.dx;
      wy[pair.a] += pair.dy;
      wx[pair.b] -= pair.dx;
      wy[pair.b] -= pair.dy;
    }
    OrientationLanes l;
    for (int i = 0; i < OrientationLanes::kLanes; ++i) {
      l.wx[i] = static_cast<float>(wx[i]);
      l.wy[i] = static_cast<float>(wy[i]);
    }
    return l;
  }();
  return lanes;
}

// Sum of eight lane accumulators in the AVX2 kernel's order: halves, then quarters, then the last pair.
inline float ReduceLanes(const float* acc) {
  const float q0 = acc[0] + acc[4], q1 = acc[1] + acc[5], q2 = acc[2] + acc[6], q3 = acc[3] + acc[7];
  const float p0 = q0 + q2, p1 = q1 + q3;
  return p0 + p1;
}

// The orientation vector of the upright integer-box means, per-lane products summed group by group.
inline void OrientationVectorPortable(const float* means, float* ox, float* oy) {
  const OrientationLanes& w = OrientationWeights();
  float ax[8] = {}, ay[8] = {};
  for (int g = 0; g < OrientationLanes::kLanes; g += 8) {
    for (int l = 0; l < 8; ++l) {
      ax[l] = ax[l] + means[g + l] * w.wx[g + l];
      ay[l] = ay[l] + means[g + l] * w.wy[g + l];
    }
  }
  *ox = ReduceLanes(ax);
  *oy = ReduceLanes(ay);
}

// The integral image sampled bilinearly at real coordinates (u, v) in integral-image units (u = x + 0.5). For a
// piecewise-constant image the integral is exactly bilinear inside each pixel, so four such samples give the
// exact sum over a box with fractional edges: sub-pixel shifts of a field change its mean smoothly.
//
// A box needs the samples at (u0, v0), (u1, v0), (u0, v1), (u1, v1). They are computed as pairs over u: one
// SSE2 lane per u, each lane doing exactly the scalar arithmetic below (the same conversions, products and sums
// in the same order), so the descriptors are bit-identical to the scalar form -- the lanes only halve the
// instruction count of FREAK's hottest loop. This file is compiled with -ffp-contract=off, so neither form is
// fused into FMAs on a -march=native build.
struct Sample {
  int iu0, iu1;
  double fu0, fu1;
};

#if defined(__SSE2__)
// [I(u0, v), I(u1, v)] with the scalar order: row value + fu * (next column - column), then the same between
// row iv and iv + 1 weighted by fv.
inline __m128d RowPair(const int32_t* row, const Sample& s, __m128d fu) {
  const __m128i lo = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + s.iu0));
  const __m128i hi = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row + s.iu1));
  const __m128i both = _mm_unpacklo_epi64(lo, hi);  // row[iu0], row[iu0+1], row[iu1], row[iu1+1]
  const __m128i at = _mm_shuffle_epi32(both, _MM_SHUFFLE(2, 0, 2, 0));
  const __m128i next = _mm_shuffle_epi32(both, _MM_SHUFFLE(3, 1, 3, 1));
  return _mm_add_pd(_mm_cvtepi32_pd(at), _mm_mul_pd(fu, _mm_cvtepi32_pd(_mm_sub_epi32(next, at))));
}

inline __m128d IntegralPair(const int32_t* integral, int stride, const Sample& s, __m128d fu, float v) {
  const int iv = static_cast<int>(v);
  const __m128d fv = _mm_set1_pd(static_cast<double>(v - static_cast<float>(iv)));
  const int32_t* row = integral + static_cast<ptrdiff_t>(iv) * stride;
  const __m128d top = RowPair(row, s, fu);
  const __m128d bottom = RowPair(row + stride, s, fu);
  return _mm_add_pd(top, _mm_mul_pd(fv, _mm_sub_pd(bottom, top)));
}

inline double BoxSum(const int32_t* integral, int stride, const Sample& s, float v0, float v1) {
  const __m128d fu = _mm_set_pd(s.fu1, s.fu0);
  const __m128d at_v0 = IntegralPair(integral, stride, s, fu, v0);
  const __m128d at_v1 = IntegralPair(integral, stride, s, fu, v1);
  double i0[2], i1[2];
  _mm_storeu_pd(i0, at_v0);
  _mm_storeu_pd(i1, at_v1);
  return i1[1] - i1[0] - i0[1] + i0[0];
}
#else
inline double IntegralAt(const int32_t* integral, int stride, int iu, double fu, float v) {
  const int iv = static_cast<int>(v);
  const double fv = v - iv;
  const int32_t* p = integral + static_cast<ptrdiff_t>(iv) * stride + iu;
  const double top = p[0] + fu * (p[1] - p[0]);
  const double bottom = p[stride] + fu * (p[stride + 1] - p[stride]);
  return top + fv * (bottom - top);
}

inline double BoxSum(const int32_t* integral, int stride, const Sample& s, float v0, float v1) {
  return IntegralAt(integral, stride, s.iu1, s.fu1, v1) - IntegralAt(integral, stride, s.iu0, s.fu0, v1) -
         IntegralAt(integral, stride, s.iu1, s.fu1, v0) + IntegralAt(integral, stride, s.iu0, s.fu0, v0);
}
#endif

// Mean intensity of the box of half-size `half` centred on (x, y) in pixel coordinates; `area` = 4 half^2.
inline float BoxMean(const int32_t* integral, int stride, float x, float y, float half, double area) {
  const float u0 = x + 0.5f - half;
  const float u1 = x + 0.5f + half;
  const float v0 = y + 0.5f - half;
  const float v1 = y + 0.5f + half;
  Sample s;
  s.iu0 = static_cast<int>(u0);
  s.iu1 = static_cast<int>(u1);
  s.fu0 = u0 - s.iu0;
  s.fu1 = u1 - s.iu1;
  return static_cast<float>(BoxSum(integral, stride, s, v0, v1) / area);
}

// The first `count` fields' means.
void FieldMeansAt(const int32_t* integral, int stride, float x, float y, const FreakPattern::ScaledField* fields,
                  int count, float cos_a, float sin_a, float* means) {
  for (int i = 0; i < count; ++i) {
    const FreakPattern::ScaledField& f = fields[i];
    means[i] = BoxMean(integral, stride, x + cos_a * f.px - sin_a * f.py, y + sin_a * f.px + cos_a * f.py, f.half,
                       f.area);
  }
}

// The first `count` integer boxes around the integral-image index `base` (the keypoint's pixel): box sum from four
// integral samples (exact in int32: a box holds at most 255 x 115^2 at the largest scale), times 1 / area.
void BoxMeansPortable(const int32_t* integral, int stride, int base, const FreakPattern::BoxLanes& box, int count,
                      float* means) {
  for (int i = 0; i < count; ++i) {
    const int32_t* top = integral + base + box.top[i] * stride;
    const int32_t* bottom = integral + base + box.bottom[i] * stride;
    const int32_t sum = (bottom[box.right[i]] - bottom[box.left[i]]) - (top[box.right[i]] - top[box.left[i]]);
    means[i] = static_cast<float>(sum) * box.inv_area[i];
  }
}

#if CFORB_FREAK_AVX2
// Four fields at a time: the scalar BoxMean's float and double operations, in the same order, one field per lane
// (float lanes for the geometry, double lanes for the bilinear sums), so the means are bit-identical to the
// portable path; the four integral samples of a row pair come from one 64-bit gather each.

// [I(u, v) for the four lanes] on one integral row pair: row value + fu * (next column - column).
__attribute__((target("avx2"))) inline __m256d RowSamples(const int32_t* integral, __m128i index, __m256d fu) {
  const __m256i pairs = _mm256_i32gather_epi64(reinterpret_cast<const long long*>(integral), index, 4);
  const __m256i split = _mm256_permutevar8x32_epi32(pairs, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7));
  const __m128i at = _mm256_castsi256_si128(split);
  const __m128i next = _mm256_extracti128_si256(split, 1);
  return _mm256_add_pd(_mm256_cvtepi32_pd(at), _mm256_mul_pd(fu, _mm256_cvtepi32_pd(_mm_sub_epi32(next, at))));
}

// I(u, v) for the four lanes: the rows iv and iv + 1 at column u, blended by fv.
__attribute__((target("avx2"))) inline __m256d IntegralSamples(const int32_t* integral, __m128i row_offset,
                                                              __m128i stride, __m128i iu, __m256d fu, __m256d fv) {
  const __m128i index = _mm_add_epi32(row_offset, iu);
  const __m256d top = RowSamples(integral, index, fu);
  const __m256d bottom = RowSamples(integral, _mm_add_epi32(index, stride), fu);
  return _mm256_add_pd(top, _mm256_mul_pd(fv, _mm256_sub_pd(bottom, top)));
}

// Fraction v - (int)v of four floats, widened to double as the scalar code does.
__attribute__((target("avx2"))) inline __m256d Fraction(__m128 v, __m128i iv) {
  return _mm256_cvtps_pd(_mm_sub_ps(v, _mm_cvtepi32_ps(iv)));
}

// The first `count` (a multiple of 4) lanes of `fields`; same arithmetic as FieldMeansAt.
__attribute__((target("avx2"))) void FieldMeansAvx2(const int32_t* integral, int stride, float x, float y,
                                                    const FreakPattern::FieldLanes& fields, int count, float cos_a,
                                                    float sin_a, float* means) {
  const __m128 vx = _mm_set1_ps(x), vy = _mm_set1_ps(y);
  const __m128 vcos = _mm_set1_ps(cos_a), vsin = _mm_set1_ps(sin_a), half_pixel = _mm_set1_ps(0.5f);
  const __m128i vstride = _mm_set1_epi32(stride);
  for (int i = 0; i < count; i += 4) {
    const __m128 px = _mm_loadu_ps(fields.px + i), py = _mm_loadu_ps(fields.py + i);
    const __m128 half = _mm_loadu_ps(fields.half + i);
    // x + cos_a * px - sin_a * py and y + sin_a * px + cos_a * py, then + 0.5 -+ half, as BoxMean.
    const __m128 cx = _mm_add_ps(_mm_sub_ps(_mm_add_ps(vx, _mm_mul_ps(vcos, px)), _mm_mul_ps(vsin, py)), half_pixel);
    const __m128 cy = _mm_add_ps(_mm_add_ps(_mm_add_ps(vy, _mm_mul_ps(vsin, px)), _mm_mul_ps(vcos, py)), half_pixel);
    const __m128 u0 = _mm_sub_ps(cx, half), u1 = _mm_add_ps(cx, half);
    const __m128 v0 = _mm_sub_ps(cy, half), v1 = _mm_add_ps(cy, half);
    const __m128i iu0 = _mm_cvttps_epi32(u0), iu1 = _mm_cvttps_epi32(u1);
    const __m128i iv0 = _mm_cvttps_epi32(v0), iv1 = _mm_cvttps_epi32(v1);
    const __m256d fu0 = Fraction(u0, iu0), fu1 = Fraction(u1, iu1);
    const __m256d fv0 = Fraction(v0, iv0), fv1 = Fraction(v1, iv1);
    const __m128i row0 = _mm_mullo_epi32(iv0, vstride), row1 = _mm_mullo_epi32(iv1, vstride);
    const __m256d i00 = IntegralSamples(integral, row0, vstride, iu0, fu0, fv0);
    const __m256d i10 = IntegralSamples(integral, row0, vstride, iu1, fu1, fv0);
    const __m256d i01 = IntegralSamples(integral, row1, vstride, iu0, fu0, fv1);
    const __m256d i11 = IntegralSamples(integral, row1, vstride, iu1, fu1, fv1);
    // BoxSum's order: I(u1, v1) - I(u0, v1) - I(u1, v0) + I(u0, v0).
    const __m256d sum = _mm256_add_pd(_mm256_sub_pd(_mm256_sub_pd(i11, i01), i10), i00);
    _mm_storeu_ps(means + i, _mm256_cvtpd_ps(_mm256_div_pd(sum, _mm256_loadu_pd(fields.area + i))));
  }
}

// The 512 comparisons, eight per byte: gather the eight a- and b-means, compare, keep the sign bits; four bytes
// are assembled and stored as one little-endian word (byte k of the row is bits 8k..8k+7 of the word).
__attribute__((target("avx2"))) void CompareAvx2(const float* means, const int32_t* a, const int32_t* b,
                                                 uint8_t* row) {
  for (int word = 0; word < Freak::kDescriptorBytes / 4; ++word) {
    uint32_t bits = 0;
    for (int k = 0; k < 4; ++k) {
      const int first = 32 * word + 8 * k;
      const __m256i ia = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + first));
      const __m256i ib = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b + first));
      const __m256 ma = _mm256_i32gather_ps(means, ia, 4);
      const __m256 mb = _mm256_i32gather_ps(means, ib, 4);
      bits |= static_cast<uint32_t>(_mm256_movemask_ps(_mm256_cmp_ps(ma, mb, _CMP_GT_OQ))) << (8 * k);
    }
    const uint8_t bytes[4] = {static_cast<uint8_t>(bits), static_cast<uint8_t>(bits >> 8),
                              static_cast<uint8_t>(bits >> 16), static_cast<uint8_t>(bits >> 24)};
    std::memcpy(row + 4 * word, bytes, 4);
  }
}

// Eight integer boxes at a time: the four corner samples by 32-bit gathers, the same integer sums and float
// product as BoxMeansPortable (exact integer arithmetic, one IEEE multiply), so the means are bit-identical.
__attribute__((target("avx2"))) void BoxMeansAvx2(const int32_t* integral, int stride, int base,
                                                  const FreakPattern::BoxLanes& box, int count, float* means) {
  const __m256i vstride = _mm256_set1_epi32(stride), vbase = _mm256_set1_epi32(base);
  for (int i = 0; i < count; i += 8) {
    const __m256i left = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(box.left + i));
    const __m256i right = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(box.right + i));
    const __m256i top = _mm256_add_epi32(
        vbase, _mm256_mullo_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(box.top + i)), vstride));
    const __m256i bottom = _mm256_add_epi32(
        vbase, _mm256_mullo_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(box.bottom + i)), vstride));
    const __m256i tl = _mm256_i32gather_epi32(integral, _mm256_add_epi32(top, left), 4);
    const __m256i tr = _mm256_i32gather_epi32(integral, _mm256_add_epi32(top, right), 4);
    const __m256i bl = _mm256_i32gather_epi32(integral, _mm256_add_epi32(bottom, left), 4);
    const __m256i br = _mm256_i32gather_epi32(integral, _mm256_add_epi32(bottom, right), 4);
    const __m256i sum = _mm256_sub_epi32(_mm256_sub_epi32(br, bl), _mm256_sub_epi32(tr, tl));
    _mm256_storeu_ps(means + i, _mm256_mul_ps(_mm256_cvtepi32_ps(sum), _mm256_loadu_ps(box.inv_area + i)));
  }
}

// OrientationVectorPortable in eight lanes: the same products and sums in the same order.
__attribute__((target("avx2"))) void OrientationVectorAvx2(const float* means, float* ox, float* oy) {
  const OrientationLanes& w = OrientationWeights();
  __m256 ax = _mm256_setzero_ps(), ay = _mm256_setzero_ps();
  for (int g = 0; g < OrientationLanes::kLanes; g += 8) {
    const __m256 m = _mm256_loadu_ps(means + g);
    ax = _mm256_add_ps(ax, _mm256_mul_ps(m, _mm256_loadu_ps(w.wx + g)));
    ay = _mm256_add_ps(ay, _mm256_mul_ps(m, _mm256_loadu_ps(w.wy + g)));
  }
  float lanes_x[8], lanes_y[8];
  _mm256_storeu_ps(lanes_x, ax);
  _mm256_storeu_ps(lanes_y, ay);
  *ox = ReduceLanes(lanes_x);
  *oy = ReduceLanes(lanes_y);
}

bool CpuHasAvx2() { return __builtin_cpu_supports("avx2"); }
#else
bool CpuHasAvx2() { return false; }
#endif

// The pair table as two index arrays (the AVX2 comparison gathers by them, the AVX-512 one permutes by them), and
// per group of 16 pairs the lanes whose a- or b-field lies in the third 16-float register of the means (fields
// 32..47), which the AVX-512 comparison fetches by a second permute.
struct PairIndices {
  static constexpr int kGroups = 512 / 16;
  int32_t a[512];
  int32_t b[512];
  uint16_t high_a[kGroups];
  uint16_t high_b[kGroups];
};

const PairIndices& PairIndexArrays() {
  static const PairIndices indices = [] {
    PairIndices p = {};
    for (int k = 0; k < 512; ++k) {
      p.a[k] = FreakPairs()[k].a;
      p.b[k] = FreakPairs()[k].b;
      p.high_a[k / 16] |= static_cast<uint16_t>((p.a[k] >= 32 ? 1u : 0u) << (k % 16));
      p.high_b[k / 16] |= static_cast<uint16_t>((p.b[k] >= 32 ? 1u : 0u) << (k % 16));
    }
    return p;
  }();
  return indices;
}

#if CFORB_FREAK_AVX2
// The means of 16 fields `index` (each < kLaneFields = 48) from the means held in three registers: a two-table
// permute reaches fields 0..31 (it reads index & 31), and the lanes in `high` (index >= 32) are replaced by a
// one-table permute of fields 32..47 (it reads index & 15) -- the mask blend folded into the permute. No memory
// access besides the index load, where the AVX2 path gathers: 128 gathers per keypoint, its largest cost.
__attribute__((target("avx512f"))) inline __m512 LaneLookUp(__m512 m0, __m512 m1, __m512 m2, const int32_t* index,
                                                            __mmask16 high) {
  const __m512i idx = _mm512_loadu_si512(index);
  return _mm512_mask_permutexvar_ps(_mm512_permutex2var_ps(m0, idx, m1), high, idx, m2);
}

// The 512 comparisons, 16 per compare: the predicate of CompareAvx2 (_CMP_GT_OQ: false for equal means and NaN),
// so the bits are the same. The 16-bit mask of pairs 16g..16g+15 is stored little-endian at byte 2g, which puts
// pair k at bit k % 8 of byte k / 8 as in ComparePortable.
__attribute__((target("avx512f"))) void CompareAvx512(const float* means, const PairIndices& pairs, uint8_t* row) {
  static_assert(FreakPattern::kLaneFields == 48, "the means fill exactly three 16-float registers");
  const __m512 m0 = _mm512_loadu_ps(means), m1 = _mm512_loadu_ps(means + 16), m2 = _mm512_loadu_ps(means + 32);
  for (int g = 0; g < PairIndices::kGroups; ++g) {
    const __m512 ma = LaneLookUp(m0, m1, m2, pairs.a + 16 * g, pairs.high_a[g]);
    const __m512 mb = LaneLookUp(m0, m1, m2, pairs.b + 16 * g, pairs.high_b[g]);
    const uint16_t bits = _mm512_cmp_ps_mask(ma, mb, _CMP_GT_OQ);
    std::memcpy(row + 2 * g, &bits, sizeof(bits));
  }
}

// Everything the AVX-512 kernels use is AVX-512 F; the OS must save the zmm state, which the builtin checks too.
bool CpuHasAvx512() { return __builtin_cpu_supports("avx512f"); }
#else
bool CpuHasAvx512() { return false; }
#endif

// A byte at a time and without branches: the outcomes are close to coin flips, so branches mispredict.
void ComparePortable(const float* means, uint8_t* row) {
  const auto& pairs = FreakPairs();
  for (int byte = 0; byte < Freak::kDescriptorBytes; ++byte) {
    const FreakPair* p = &pairs[8 * byte];
    unsigned bits = 0;
    for (int k = 0; k < 8; ++k) bits |= static_cast<unsigned>(means[p[k].a] > means[p[k].b]) << k;
    row[byte] = static_cast<uint8_t>(bits);
  }
}

// The comparisons by the fastest kernel the pattern's options and CPU allow.
inline void CompareRow(const FreakPattern& pattern, const PairIndices& indices, const float* means, uint8_t* row) {
#if CFORB_FREAK_AVX2
  if (pattern.UsesAvx512()) {
    CompareAvx512(means, indices, row);
    return;
  }
  if (pattern.UsesAvx2()) {
    CompareAvx2(means, indices.a, indices.b, row);
    return;
  }
#endif
  ComparePortable(means, row);
}

// Keypoint indices by pixel row, top to bottom: a counting sort (the order within a row does not matter, each
// keypoint is described on its own). Rows outside the image, and NaN, are clamped to it; they fail the fit test.
std::vector<int> RowOrder(const std::vector<cv::KeyPoint>& keypoints, int rows) {
  std::vector<int> row_of(keypoints.size());
  std::vector<int> start(static_cast<size_t>(rows) + 1, 0);
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const float y = keypoints[i].pt.y;
    row_of[i] = y >= 0.0f ? (y < static_cast<float>(rows) ? static_cast<int>(y) : rows - 1) : 0;
    ++start[row_of[i] + 1];
  }
  for (int r = 0; r < rows; ++r) start[r + 1] += start[r];
  std::vector<int> order(keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) order[start[row_of[i]]++] = static_cast<int>(i);
  return order;
}

}  // namespace

void FreakOptions::Check() const {
  if (!(pattern_scale > 0.0f) || !std::isfinite(pattern_scale)) {
    throw std::invalid_argument("FreakOptions: pattern_scale must be positive and finite, got " +
                                std::to_string(pattern_scale));
  }
  if (n_octaves < 1 || n_octaves > 8) {
    throw std::invalid_argument("FreakOptions: n_octaves must be in [1, 8], got " + std::to_string(n_octaves));
  }
}

const std::array<FreakField, FreakPattern::kNumFields>& FreakPattern::UnitPattern() {
  static const auto pattern = BuildUnitPattern();
  return pattern;
}

FreakPattern::FreakPattern(const FreakOptions& options) : options_(options) {
  options_.Check();
  num_scales_ = kScalesPerOctave * options_.n_octaves;
  scales_.resize(num_scales_);
  for (int k = 0; k < num_scales_; ++k) scales_[k] = 0.5f * std::pow(2.0f, static_cast<float>(k) / kScalesPerOctave);
  // Half a pixel is the smallest box: below it the box mean is bilinear interpolation of the image anyway.
  constexpr float kMinHalfSize = 0.5f;
  scaled_fields_.resize(static_cast<size_t>(num_scales_) * kNumFields);
  for (int k = 0; k < num_scales_; ++k) {
    const float scale_px = options_.pattern_scale * scales_[k];
    for (int i = 0; i < kNumFields; ++i) {
      ScaledField& f = scaled_fields_[static_cast<size_t>(k) * kNumFields + i];
      f.px = UnitPattern()[i].x * scale_px;
      f.py = UnitPattern()[i].y * scale_px;
      f.half = std::max(UnitPattern()[i].sigma * scale_px, kMinHalfSize);
      f.area = 4.0 * f.half * f.half;
    }
  }
  // The same fields as lanes; the pad lanes repeat the centre field so that their samples stay inside the image.
  field_lanes_.resize(num_scales_);
  for (int k = 0; k < num_scales_; ++k) {
    for (int i = 0; i < kLaneFields; ++i) {
      const ScaledField& f = scaled_fields_[static_cast<size_t>(k) * kNumFields + std::min(i, kNumFields - 1)];
      field_lanes_[k].px[i] = f.px;
      field_lanes_[k].py[i] = f.py;
      field_lanes_[k].half[i] = f.half;
      field_lanes_[k].area[i] = f.area;
    }
  }
  use_avx2_ = options_.allow_avx2 && CpuHasAvx2();
  use_avx512_ = use_avx2_ && options_.allow_avx512 && CpuHasAvx512();
  box_tables_ = std::make_shared<BoxTableCache>(num_scales_);
}

cv::Mat FreakPattern::Integral(const cv::Mat& gray) {
  cv::Mat integral;
  cv::integral(gray, integral, CV_32S);
  return integral;
}

int FreakPattern::ScaleIndex(const cv::KeyPoint& keypoint) const {
  // Index 0 is half the reference size; without scale normalisation every keypoint takes the reference size.
  // A keypoint without a usable size (0, negative, NaN) is treated as the reference size too.
  const bool sized = options_.scale_normalized && keypoint.size > 0.0f;
  const float relative = sized ? keypoint.size / Freak::kReferenceKeypointSize : 1.0f;
  const int index = static_cast<int>(std::lround(std::log2(relative / 0.5f) * kScalesPerOctave));
  return std::clamp(index, 0, num_scales_ - 1);
}

float FreakPattern::RadiusFor(const cv::KeyPoint& keypoint) const {
  return options_.pattern_scale * scales_[ScaleIndex(keypoint)];
}

bool FreakPattern::FieldMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, float* means) const {
  float lanes[kLaneFields];
  if (!LaneMeans(integral, keypoint, lanes)) return false;
  std::copy(lanes, lanes + kNumFields, means);
  return true;
}

bool FreakPattern::LaneMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, float* means) const {
  return LaneMeans(integral, ScaleIndex(*keypoint), keypoint, means);
}

bool FreakPattern::LaneMeans(const cv::Mat& integral, int scale, cv::KeyPoint* keypoint, float* means) const {
  return options_.integer_boxes ? IntegerMeans(integral, keypoint, scale, means)
                                : SubPixelMeans(integral, keypoint, scale, means);
}

namespace {

// Orientation (paper eq. 3): O = 1/M sum over the long pairs of (I(Pa) - I(Pb)) (Pa - Pb) / |Pa - Pb|, on the
// upright pattern's means; 1/M does not change the angle. Radians in (-pi, pi].
float OrientationAngle(const float* means) {
  float ox = 0.0f;
  float oy = 0.0f;
  for (const OrientationPair& pair : OrientationPairs()) {
    const float diff = means[pair.a] - means[pair.b];
    ox += diff * pair.dx;
    oy += diff * pair.dy;
  }
  return std::atan2(oy, ox);
}

float Degrees(float angle) {
  float degrees = angle * static_cast<float>(180.0 / kPi);
  if (degrees < 0.0f) degrees += 360.0f;
  return degrees;
}

}  // namespace

bool FreakPattern::SubPixelMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, int scale, float* means) const {
  const float x = keypoint->pt.x;
  const float y = keypoint->pt.y;
  const int cols = integral.cols - 1;
  const int rows = integral.rows - 1;
  const float radius = options_.pattern_scale * scales_[scale];
  // Every box stays inside [0, cols-1] x [0, rows-1] widened by half a pixel, so bilinear integral samples never
  // read past the last integral column/row.
  if (!(x - radius >= 0.0f && y - radius >= 0.0f && x + radius <= cols - 1 && y + radius <= rows - 1)) return false;

  const auto* data = integral.ptr<int32_t>();
  const int stride = static_cast<int>(integral.step1());
  const ScaledField* fields = &scaled_fields_[static_cast<size_t>(scale) * kNumFields];
  auto field_means = [&](int count, float cos_a, float sin_a) {
#if CFORB_FREAK_AVX2
    if (use_avx2_) {
      FieldMeansAvx2(data, stride, x, y, field_lanes_[scale], (count + 3) / 4 * 4, cos_a, sin_a, means);
      return;
    }
#endif
    FieldMeansAt(data, stride, x, y, fields, count, cos_a, sin_a, means);
  };
  if (!options_.orientation_normalized) {
    field_means(kNumFields, 1.0f, 0.0f);
    return true;
  }
  // The orientation pairs use only the five outer rings, so the upright pass computes just those fields.
  field_means(kOrientationFields, 1.0f, 0.0f);
  const float angle = OrientationAngle(means);
  field_means(kNumFields, std::cos(angle), std::sin(angle));
  keypoint->angle = Degrees(angle);
  return true;
}

bool FreakPattern::IntegerMeans(const cv::Mat& integral, cv::KeyPoint* keypoint, int scale, float* means) const {
  // The keypoint's pixel (round half up); the tables' corners lie within [-floor(radius), floor(radius) + 1] of
  // it, so the sub-pixel path's fit test, made on the pixel, keeps every integral index in the image.
  const int kx = static_cast<int>(std::floor(keypoint->pt.x + 0.5f));
  const int ky = static_cast<int>(std::floor(keypoint->pt.y + 0.5f));
  const int cols = integral.cols - 1;
  const int rows = integral.rows - 1;
  const float radius = options_.pattern_scale * scales_[scale];
  const float x = static_cast<float>(kx), y = static_cast<float>(ky);
  if (!(x - radius >= 0.0f && y - radius >= 0.0f && x + radius <= cols - 1 && y + radius <= rows - 1)) return false;

  const auto* data = integral.ptr<int32_t>();
  const int stride = static_cast<int>(integral.step1());
  const int base = ky * stride + kx;
  const BoxLanes* tables = BoxTables(scale);
  auto box_means = [&](const BoxLanes& box, int count) {
#if CFORB_FREAK_AVX2
    if (use_avx2_) {
      BoxMeansAvx2(data, stride, base, box, (count + 7) / 8 * 8, means);
      return;
    }
#endif
    BoxMeansPortable(data, stride, base, box, count, means);
  };
  if (!options_.orientation_normalized) {
    box_means(tables[0], kNumFields);
    return true;
  }
  box_means(tables[0], OrientationLanes::kLanes);
  float ox = 0.0f, oy = 0.0f;
#if CFORB_FREAK_AVX2
  if (use_avx2_) {
    OrientationVectorAvx2(means, &ox, &oy);
  } else {
    OrientationVectorPortable(means, &ox, &oy);
  }
#else
  OrientationVectorPortable(means, &ox, &oy);
#endif
  const float angle = std::atan2(oy, ox);
  // Nearest bin; bin b is the pattern turned by 2 pi b / kOrientationBins (counter-clockwise in x right, y down
  // terms, as the sub-pixel rotation).
  const int bin = static_cast<int>(std::floor(angle * static_cast<float>(kOrientationBins / (2.0 * kPi)) + 0.5f)) &
                  (kOrientationBins - 1);
  box_means(tables[bin], kNumFields);
  keypoint->angle = Degrees(angle);
  return true;
}

struct FreakPattern::BoxTableCache {
  explicit BoxTableCache(int num_scales) : built(new std::atomic<bool>[num_scales]), tables(num_scales) {
    for (int k = 0; k < num_scales; ++k) built[k].store(false, std::memory_order_relaxed);
  }
  std::unique_ptr<std::atomic<bool>[]> built;  // tables[k] is complete (read without the lock once true)
  std::mutex mutex;                             // serialises building
  std::vector<std::vector<BoxLanes>> tables;    // kOrientationBins per scale, empty until built
};

// Double-checked: one acquire load per keypoint once built (std::call_once cost ~50 instructions per call here).
const FreakPattern::BoxLanes* FreakPattern::BoxTables(int scale) const {
  BoxTableCache& cache = *box_tables_;
  if (!cache.built[scale].load(std::memory_order_acquire)) {
    std::lock_guard<std::mutex> lock(cache.mutex);
    if (!cache.built[scale].load(std::memory_order_relaxed)) {
      BuildBoxTables(scale);
      cache.built[scale].store(true, std::memory_order_release);
    }
  }
  return cache.tables[scale].data();
}

void FreakPattern::BuildBoxTables(int scale) const {
  static_assert((kOrientationBins & (kOrientationBins - 1)) == 0, "bins are wrapped with a mask");
  const ScaledField* fields = &scaled_fields_[static_cast<size_t>(scale) * kNumFields];
  // Corners are clamped to the pattern's pixel radius so that the fit test bounds every read (see IntegerMeans).
  const double reach = std::floor(options_.pattern_scale * scales_[scale]);
  std::vector<BoxLanes>& tables = box_tables_->tables[scale];
  tables.resize(kOrientationBins);
  for (int bin = 0; bin < kOrientationBins; ++bin) {
    const double angle = 2.0 * kPi * bin / kOrientationBins;
    const double c = bin == 0 ? 1.0 : std::cos(angle), s = bin == 0 ? 0.0 : std::sin(angle);
    BoxLanes& box = tables[bin];
    for (int i = 0; i < kLaneFields; ++i) {
      const ScaledField& f = fields[std::min(i, kNumFields - 1)];  // pad lanes repeat the centre field
      // The sub-pixel path's box [centre + 0.5 - half, centre + 0.5 + half) in integral coordinates, with each
      // edge rounded to the nearest grid line (half up, so a one-pixel box on the pixel stays one pixel).
      const double cx = c * f.px - s * f.py + 0.5, cy = s * f.px + c * f.py + 0.5;
      auto edge = [&](double u) { return static_cast<int32_t>(std::clamp(std::floor(u + 0.5), -reach, reach + 1)); };
      box.left[i] = edge(cx - f.half);
      box.right[i] = std::max(edge(cx + f.half), box.left[i] + 1);
      box.top[i] = edge(cy - f.half);
      box.bottom[i] = std::max(edge(cy + f.half), box.top[i] + 1);
      box.inv_area[i] = 1.0f / static_cast<float>((box.right[i] - box.left[i]) * (box.bottom[i] - box.top[i]));
    }
  }
}

const std::array<FreakPair, 512>& FreakPairs() {
  static const std::array<FreakPair, 512> pairs = {{
#include "cforb/features/freak_pairs.inc"
  }};
  return pairs;
}

cv::Ptr<Freak> Freak::create(const FreakOptions& options) { return cv::makePtr<Freak>(options); }

Freak::Freak(const FreakOptions& options) : options_(options), pattern_(options) {}

void Freak::Compare(const float* lane_means, uint8_t* row) const {
  CompareRow(pattern_, PairIndexArrays(), lane_means, row);
}

void Freak::detectAndCompute(cv::InputArray image, cv::InputArray /*mask*/, std::vector<cv::KeyPoint>& keypoints,
                             cv::OutputArray descriptors, bool useProvidedKeypoints) {
  if (!useProvidedKeypoints) {
    throw std::invalid_argument("Freak is a descriptor only: detect keypoints first (e.g. cv::ORB), then compute()");
  }
  cv::Mat gray = image.getMat();
  if (gray.empty()) throw std::invalid_argument("Freak::compute: empty image");
  if (gray.depth() != CV_8U || (gray.channels() != 1 && gray.channels() != 3 && gray.channels() != 4)) {
    throw std::invalid_argument("Freak::compute: image must be 8-bit grey, BGR or BGRA");
  }
  if (gray.channels() == 3) cv::cvtColor(gray, gray, cv::COLOR_BGR2GRAY);
  if (gray.channels() == 4) cv::cvtColor(gray, gray, cv::COLOR_BGRA2GRAY);

  const cv::Mat integral = FreakPattern::Integral(gray);
  cv::Mat out(static_cast<int>(keypoints.size()), kDescriptorBytes, CV_8U);
  // Visiting keypoints top to bottom keeps the integral rows they read in cache (ORB returns them by level and
  // response, i.e. scattered); rows are written back in the caller's order.
  const std::vector<int> by_row = RowOrder(keypoints, gray.rows);
  std::vector<uint8_t> fits(keypoints.size(), 0);
  // Zeroed once: the sub-pixel kernels leave the last pad lanes unwritten, and CompareAvx512 loads all 48 (it never
  // selects a pad lane, but loads nothing indeterminate either).
  alignas(64) float means[FreakPattern::kLaneFields] = {};
  const PairIndices& indices = PairIndexArrays();
  // Keypoints of one detector level share one size, so the scale index (a log2 and a rounding) is computed once
  // per run of equal sizes.
  float last_size = std::numeric_limits<float>::quiet_NaN();
  int scale = 0;
  for (int i : by_row) {
    if (!(keypoints[i].size == last_size)) {
      scale = pattern_.ScaleIndex(keypoints[i]);
      last_size = keypoints[i].size;
    }
    fits[i] = pattern_.LaneMeans(integral, scale, &keypoints[i], means);
    if (!fits[i]) continue;
    CompareRow(pattern_, indices, means, out.ptr<uint8_t>(i));
  }
  // Compact keypoints and rows together, in place (row `kept` <= i never overwrites an unread row).
  int kept = 0;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    if (!fits[i]) continue;
    if (kept != static_cast<int>(i)) {
      keypoints[kept] = keypoints[i];
      std::memcpy(out.ptr<uint8_t>(kept), out.ptr<uint8_t>(static_cast<int>(i)), kDescriptorBytes);
    }
    ++kept;
  }
  keypoints.resize(kept);
  // A cv::Mat output takes the rows without a copy (other output kinds copy).
  descriptors.assign(kept == out.rows ? out : out.rowRange(0, kept));
}

}  // namespace cforb
