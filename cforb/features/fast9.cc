#include "cforb/features/fast9.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The AVX2 and AVX-512 kernels are compiled for their instruction sets by target pragmas and chosen at run time
// (as in freak.cc), so the default x86-64 build stays portable.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && defined(__SSE2__)
#define CFORB_FAST9_AVX2 1
#include <immintrin.h>
#else
#define CFORB_FAST9_AVX2 0
#endif

namespace cforb {
namespace {

// cv::FAST's circle of 16 (makeOffsets, fast_score.cpp) as (dx, dy); any cyclic order gives the same arcs.
constexpr int kCircle[16][2] = {{0, 3},  {1, 3},   {2, 2},   {3, 1},   {3, 0},  {3, -1}, {2, -2}, {1, -3},
                                {0, -3}, {-1, -3}, {-2, -2}, {-3, -1}, {-3, 0}, {-3, 1}, {-2, 2}, {-1, 3}};

// ---- scalar reference -------------------------------------------------------------------------------------------

int ScoreScalar(const uchar* const rows[7], int x, int threshold) {
  const int v = rows[3][x];
  int s = 0;
  for (int sign : {1, -1}) {
    int d[16];
    for (int k = 0; k < 16; ++k) d[k] = sign * (v - rows[3 + kCircle[k][1]][x + kCircle[k][0]]);
    for (int start = 0; start < 16; ++start) {
      int arc_min = d[start];
      for (int k = 1; k < 9; ++k) arc_min = std::min(arc_min, d[(start + k) & 15]);
      s = std::max(s, arc_min);
    }
  }
  return s > threshold ? s - 1 : 0;
}

void ScoreRowScalar(const uchar* const rows[7], int x_begin, int x_end, int threshold, uchar* out) {
  for (int x = x_begin; x < x_end; ++x) out[x] = static_cast<uchar>(ScoreScalar(rows, x, threshold));
}

void MaximaRowScalar(const uchar* above, const uchar* here, const uchar* below, int x_begin, int x_end,
                     std::vector<int>* xs) {
  for (int x = x_begin; x < x_end; ++x) {
    const int s = here[x];
    if (s > here[x - 1] && s > here[x + 1] && s > above[x - 1] && s > above[x] && s > above[x + 1] &&
        s > below[x - 1] && s > below[x] && s > below[x + 1]) {
      xs->push_back(x);
    }
  }
}

// ---- SSE2 (x86-64 baseline) -------------------------------------------------------------------------------------

#if defined(__SSE2__)
namespace sse2 {
using V = __m128i;
constexpr int kLanes = 16;
using Mask = uint32_t;
constexpr Mask kLaneBits = 0xffffu;
inline V Load(const uchar* p) { return _mm_loadu_si128(reinterpret_cast<const V*>(p)); }
inline void Store(uchar* p, V v) { _mm_storeu_si128(reinterpret_cast<V*>(p), v); }
inline V Set1(uchar c) { return _mm_set1_epi8(static_cast<char>(c)); }
inline V Zero() { return _mm_setzero_si128(); }
inline V SubSat(V a, V b) { return _mm_subs_epu8(a, b); }
inline V Min(V a, V b) { return _mm_min_epu8(a, b); }
inline V Max(V a, V b) { return _mm_max_epu8(a, b); }
inline V Sub(V a, V b) { return _mm_sub_epi8(a, b); }
inline V AndNot(V a, V b) { return _mm_andnot_si128(a, b); }
inline V EqualMask(V a, V b) { return _mm_cmpeq_epi8(a, b); }
inline Mask MoveMask(V v) { return static_cast<Mask>(_mm_movemask_epi8(v)); }
#include "cforb/features/fast9_kernel.inc"
}  // namespace sse2
#endif

// ---- AVX2, chosen at run time -----------------------------------------------------------------------------------

#if CFORB_FAST9_AVX2
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
namespace avx2 {
using V = __m256i;
constexpr int kLanes = 32;
using Mask = uint32_t;
constexpr Mask kLaneBits = 0xffffffffu;
inline V Load(const uchar* p) { return _mm256_loadu_si256(reinterpret_cast<const V*>(p)); }
inline void Store(uchar* p, V v) { _mm256_storeu_si256(reinterpret_cast<V*>(p), v); }
inline V Set1(uchar c) { return _mm256_set1_epi8(static_cast<char>(c)); }
inline V Zero() { return _mm256_setzero_si256(); }
inline V SubSat(V a, V b) { return _mm256_subs_epu8(a, b); }
inline V Min(V a, V b) { return _mm256_min_epu8(a, b); }
inline V Max(V a, V b) { return _mm256_max_epu8(a, b); }
inline V Sub(V a, V b) { return _mm256_sub_epi8(a, b); }
inline V AndNot(V a, V b) { return _mm256_andnot_si256(a, b); }
inline V EqualMask(V a, V b) { return _mm256_cmpeq_epi8(a, b); }
inline Mask MoveMask(V v) { return static_cast<Mask>(_mm256_movemask_epi8(v)); }
#include "cforb/features/fast9_kernel.inc"
}  // namespace avx2
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
bool CpuHasAvx2() { return __builtin_cpu_supports("avx2"); }

// ---- AVX-512 (BW for the byte operations), chosen at run time -----------------------------------------------------
// 64 pixels per block: scoring is most of detection and is bound by the vector width.

#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx512f,avx512bw"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw")
#endif
namespace avx512 {
using V = __m512i;
constexpr int kLanes = 64;
using Mask = uint64_t;
constexpr Mask kLaneBits = ~Mask{0};
inline V Load(const uchar* p) { return _mm512_loadu_si512(p); }
inline void Store(uchar* p, V v) { _mm512_storeu_si512(p, v); }
inline V Set1(uchar c) { return _mm512_set1_epi8(static_cast<char>(c)); }
inline V Zero() { return _mm512_setzero_si512(); }
inline V SubSat(V a, V b) { return _mm512_subs_epu8(a, b); }
inline V Min(V a, V b) { return _mm512_min_epu8(a, b); }
inline V Max(V a, V b) { return _mm512_max_epu8(a, b); }
inline V Sub(V a, V b) { return _mm512_sub_epi8(a, b); }
inline V AndNot(V a, V b) { return _mm512_andnot_si512(a, b); }
inline V EqualMask(V a, V b) { return _mm512_movm_epi8(_mm512_cmpeq_epi8_mask(a, b)); }
inline Mask MoveMask(V v) { return static_cast<Mask>(_mm512_movepi8_mask(v)); }
#include "cforb/features/fast9_kernel.inc"
}  // namespace avx512
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
bool CpuHasAvx512() { return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw"); }
#else
bool CpuHasAvx2() { return false; }
bool CpuHasAvx512() { return false; }
#endif

// ---- the driver -------------------------------------------------------------------------------------------------

using ScoreRowFn = void (*)(const uchar* const*, int, int, int, uchar*);
using MaximaRowFn = void (*)(const uchar*, const uchar*, const uchar*, int, int, std::vector<int>*);

struct Kernels {
  ScoreRowFn score_row;
  MaximaRowFn maxima_row;
  int lanes;  // the score rows need this many readable bytes past their end
};

Kernels ChooseKernels(Fast9Path path) {
  if (path == Fast9Path::kAuto) {
    path = CpuHasAvx512() ? Fast9Path::kAvx512 : CpuHasAvx2() ? Fast9Path::kAvx2 : Fast9Path::kSse2;
  }
#if CFORB_FAST9_AVX2
  if (path == Fast9Path::kAvx512) {
    if (!CpuHasAvx512()) throw std::invalid_argument("DetectFast9: this CPU has no AVX-512 (F and BW)");
    return {avx512::ScoreRow, avx512::MaximaRow, avx512::kLanes};
  }
  if (path == Fast9Path::kAvx2) {
    if (!CpuHasAvx2()) throw std::invalid_argument("DetectFast9: this CPU has no AVX2");
    return {avx2::ScoreRow, avx2::MaximaRow, avx2::kLanes};
  }
#else
  if (path == Fast9Path::kAvx2 || path == Fast9Path::kAvx512) {
    throw std::invalid_argument("DetectFast9: built without the AVX2 and AVX-512 paths");
  }
#endif
#if defined(__SSE2__)
  if (path == Fast9Path::kSse2) return {sse2::ScoreRow, sse2::MaximaRow, sse2::kLanes};
#else
  if (path == Fast9Path::kSse2) path = Fast9Path::kScalar;  // kAuto without SSE2
#endif
  return {ScoreRowScalar, MaximaRowScalar, 1};
}

}  // namespace

bool Fast9PathAvailable(Fast9Path path) {
  switch (path) {
    case Fast9Path::kAvx2:
      return CpuHasAvx2();
    case Fast9Path::kAvx512:
      return CpuHasAvx512();
    case Fast9Path::kSse2:
#if defined(__SSE2__)
      return true;
#else
      return false;
#endif
    default:
      return true;
  }
}

void DetectFast9(const cv::Mat& image, int threshold, int border, std::vector<cv::KeyPoint>* keypoints,
                 Fast9Path path) {
  if (image.empty() || image.type() != CV_8UC1) throw std::invalid_argument("DetectFast9: image must be 8-bit grey");
  if (threshold < 1 || threshold > 255) throw std::invalid_argument("DetectFast9: threshold must be in [1, 255]");
  // cv::FAST scores rows and columns [3, size - 4]; the suppression of a corner at border reads border - 1.
  if (border < 4) throw std::invalid_argument("DetectFast9: border must be >= 4, got " + std::to_string(border));
  keypoints->clear();
  // runByImageBorder keeps x in [border, cols - border), and nothing when the image is not wider than 2 borders.
  if (image.cols <= 2 * border || image.rows <= 2 * border) return;
  const Kernels kernels = ChooseKernels(path);
  const int x_begin = border, x_end = image.cols - border;
  const int y_begin = border, y_end = image.rows - border;
  // Scores are needed one pixel around the kept region; the vector row kernel needs at least its lane count.
  int score_begin = x_begin - 1, score_end = x_end + 1;
  const ScoreRowFn score_row = score_end - score_begin >= kernels.lanes ? kernels.score_row : ScoreRowScalar;
  const MaximaRowFn maxima_row = kernels.maxima_row;

  // Three rolling score rows, zero outside [score_begin, score_end), with room for the kernels' reads past x_end.
  constexpr int kMaxLanes = 64;
  const size_t stride = static_cast<size_t>(image.cols) + 2 * kMaxLanes + 2;
  std::vector<uchar> buffer(3 * stride, 0);
  auto score_line = [&](int y) { return buffer.data() + static_cast<size_t>((y - y_begin + 3) % 3) * stride; };
  auto score = [&](int y) {
    const uchar* rows[7];
    for (int dy = -3; dy <= 3; ++dy) rows[3 + dy] = image.ptr<uchar>(y + dy);
    score_row(rows, score_begin, score_end, threshold, score_line(y));
  };

  std::vector<int> xs;
  xs.reserve(static_cast<size_t>(x_end - x_begin));
  score(y_begin - 1);
  score(y_begin);
  for (int y = y_begin; y < y_end; ++y) {
    score(y + 1);
    const uchar* here = score_line(y);
    xs.clear();
    maxima_row(score_line(y - 1), here, score_line(y + 1), x_begin, x_end, &xs);
    for (int x : xs) {
      keypoints->emplace_back(static_cast<float>(x), static_cast<float>(y), 7.f, -1.f, static_cast<float>(here[x]));
    }
  }
}

}  // namespace cforb
