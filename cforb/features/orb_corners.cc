#include "cforb/features/orb_corners.h"

#include "cforb/features/fast9.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The AVX2 kernel is compiled for AVX2 by function attribute and chosen at run time (as in freak.cc).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && defined(__SSE2__)
#define CFORB_ORB_AVX2 1
#include <immintrin.h>
#else
#define CFORB_ORB_AVX2 0
#endif

namespace cforb {
namespace {

// cv::ORB's Harris response (orb.cpp, HarrisResponses) with its constants and its float evaluation order, so the
// ranking -- and therefore the kept keypoints -- match ORB's bit for bit. This file is compiled with
// -ffp-contract=off so that a -march=native build cannot fuse the products differently from OpenCV's build.
constexpr int kBlock = 7;
constexpr int kHalf = kBlock / 2;

// The structure-tensor sums a = sum ix^2, b = sum iy^2, c = sum ix iy of the 7x7 block at `origin` (its top-left
// pixel), with ORB's 3x3 Sobel gradients.
struct Tensor {
  int a = 0, b = 0, c = 0;
};

Tensor TensorScalar(const uchar* origin, int step) {
  Tensor t;
  for (int row = 0; row < kBlock; ++row) {
    for (int col = 0; col < kBlock; ++col) {
      const uchar* p = origin + row * step + col;
      const int ix = (p[1] - p[-1]) * 2 + (p[-step + 1] - p[-step - 1]) + (p[step + 1] - p[step - 1]);
      const int iy = (p[step] - p[-step]) * 2 + (p[step - 1] - p[-step - 1]) + (p[step + 1] - p[-step + 1]);
      t.a += ix * ix;
      t.b += iy * iy;
      t.c += ix * iy;
    }
  }
  return t;
}

#if defined(__SSE2__)
// The same integer sums with the block's 7 columns in 16-bit lanes (the 8th lane masked off): |ix|, |iy| <= 1020,
// so the products and their pairwise sums (_mm_madd_epi16) fit, and the totals are exactly the scalar ones.
// Reads 16 bytes from origin - 1 on each of the 9 rows: the caller checks they are inside the image.
struct RowLanes {
  __m128i left, centre, right;  // columns -1..6, 0..7, 1..8 of the block, as 16-bit lanes
};

inline RowLanes LoadRow(const uchar* p) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p - 1));
  return {_mm_unpacklo_epi8(bytes, zero), _mm_unpacklo_epi8(_mm_srli_si128(bytes, 1), zero),
          _mm_unpacklo_epi8(_mm_srli_si128(bytes, 2), zero)};
}

inline int HorizontalSum(__m128i v) {
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(1, 0, 3, 2)));
  v = _mm_add_epi32(v, _mm_shuffle_epi32(v, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm_cvtsi128_si32(v);
}

Tensor TensorSse2(const uchar* origin, int step) {
  const __m128i seven_lanes = _mm_setr_epi16(-1, -1, -1, -1, -1, -1, -1, 0);
  __m128i a = _mm_setzero_si128(), b = a, c = a;
  RowLanes above = LoadRow(origin - step), here = LoadRow(origin);
  for (int row = 0; row < kBlock; ++row) {
    const RowLanes below = LoadRow(origin + (row + 1) * step);
    // ix = (p[1] - p[-1]) * 2 + (p[-step+1] - p[-step-1]) + (p[step+1] - p[step-1]), iy likewise down the rows.
    __m128i ix = _mm_sub_epi16(here.right, here.left);
    ix = _mm_add_epi16(_mm_add_epi16(ix, ix), _mm_add_epi16(_mm_sub_epi16(above.right, above.left),
                                                            _mm_sub_epi16(below.right, below.left)));
    __m128i iy = _mm_sub_epi16(below.centre, above.centre);
    iy = _mm_add_epi16(_mm_add_epi16(iy, iy), _mm_add_epi16(_mm_sub_epi16(below.left, above.left),
                                                            _mm_sub_epi16(below.right, above.right)));
    ix = _mm_and_si128(ix, seven_lanes);
    iy = _mm_and_si128(iy, seven_lanes);
    a = _mm_add_epi32(a, _mm_madd_epi16(ix, ix));
    b = _mm_add_epi32(b, _mm_madd_epi16(iy, iy));
    c = _mm_add_epi32(c, _mm_madd_epi16(ix, iy));
    above = here;
    here = below;
  }
  Tensor t;
  t.a = HorizontalSum(a);
  t.b = HorizontalSum(b);
  t.c = HorizontalSum(c);
  return t;
}
#endif

#if CFORB_ORB_AVX2
// Two blocks at once, TensorSse2's operations on block A in the low and block B in the high 128-bit half (the
// byte shifts and unpacks of AVX2 stay within their half), so each block's sums are TensorSse2's exactly.
struct RowLanes2 {
  __m256i left, centre, right;
};

__attribute__((target("avx2"))) inline RowLanes2 LoadRow2(const uchar* a, const uchar* b) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256i bytes = _mm256_inserti128_si256(
      _mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a - 1))),
      _mm_loadu_si128(reinterpret_cast<const __m128i*>(b - 1)), 1);
  return {_mm256_unpacklo_epi8(bytes, zero), _mm256_unpacklo_epi8(_mm256_srli_si256(bytes, 1), zero),
          _mm256_unpacklo_epi8(_mm256_srli_si256(bytes, 2), zero)};
}

__attribute__((target("avx2"))) void TensorAvx2Pair(const uchar* origin_a, const uchar* origin_b, int step,
                                                    Tensor* ta, Tensor* tb) {
  const __m256i seven_lanes = _mm256_setr_epi16(-1, -1, -1, -1, -1, -1, -1, 0, -1, -1, -1, -1, -1, -1, -1, 0);
  __m256i a = _mm256_setzero_si256(), b = a, c = a;
  RowLanes2 above = LoadRow2(origin_a - step, origin_b - step), here = LoadRow2(origin_a, origin_b);
  for (int row = 0; row < kBlock; ++row) {
    const RowLanes2 below = LoadRow2(origin_a + (row + 1) * step, origin_b + (row + 1) * step);
    __m256i ix = _mm256_sub_epi16(here.right, here.left);
    ix = _mm256_add_epi16(_mm256_add_epi16(ix, ix), _mm256_add_epi16(_mm256_sub_epi16(above.right, above.left),
                                                                      _mm256_sub_epi16(below.right, below.left)));
    __m256i iy = _mm256_sub_epi16(below.centre, above.centre);
    iy = _mm256_add_epi16(_mm256_add_epi16(iy, iy), _mm256_add_epi16(_mm256_sub_epi16(below.left, above.left),
                                                                      _mm256_sub_epi16(below.right, above.right)));
    ix = _mm256_and_si256(ix, seven_lanes);
    iy = _mm256_and_si256(iy, seven_lanes);
    a = _mm256_add_epi32(a, _mm256_madd_epi16(ix, ix));
    b = _mm256_add_epi32(b, _mm256_madd_epi16(iy, iy));
    c = _mm256_add_epi32(c, _mm256_madd_epi16(ix, iy));
    above = here;
    here = below;
  }
  ta->a = HorizontalSum(_mm256_castsi256_si128(a));
  ta->b = HorizontalSum(_mm256_castsi256_si128(b));
  ta->c = HorizontalSum(_mm256_castsi256_si128(c));
  tb->a = HorizontalSum(_mm256_extracti128_si256(a, 1));
  tb->b = HorizontalSum(_mm256_extracti128_si256(b, 1));
  tb->c = HorizontalSum(_mm256_extracti128_si256(c, 1));
}

bool CpuHasAvx2() { return __builtin_cpu_supports("avx2"); }
#else
bool CpuHasAvx2() { return false; }
#endif

// ORB's response from the tensor sums, in its float evaluation order.
float HarrisResponse(const Tensor& t) {
  constexpr float kHarrisK = 0.04f;
  const float scale = 1.f / ((1 << 2) * kBlock * 255.f);
  const float scale_sq_sq = scale * scale * scale * scale;
  const int a = t.a, b = t.b, c = t.c;
  return ((float)a * b - (float)c * c - kHarrisK * ((float)a + b) * ((float)a + b)) * scale_sq_sq;
}

const uchar* BlockOrigin(const cv::Mat& image, const cv::KeyPoint& kp) {
  return image.ptr<uchar>(cvRound(kp.pt.y) - kHalf) + (cvRound(kp.pt.x) - kHalf);
}

// The 16-byte row loads of the vector paths reach column x0 + 14 of a block whose left column is x0.
bool VectorLoadsFit(const cv::Mat& image, const cv::KeyPoint& kp) {
  return cvRound(kp.pt.x) - kHalf + 15 <= image.cols;
}

Tensor TensorOne(const cv::Mat& image, const cv::KeyPoint& kp) {
  const int step = static_cast<int>(image.step);
#if defined(__SSE2__)
  // Nearer the right border than the row loads reach, the scalar loop does the block.
  return VectorLoadsFit(image, kp) ? TensorSse2(BlockOrigin(image, kp), step) : TensorScalar(BlockOrigin(image, kp), step);
#else
  return TensorScalar(BlockOrigin(image, kp), step);
#endif
}

void HarrisResponses(const cv::Mat& image, bool allow_avx2, std::vector<cv::KeyPoint>* keypoints) {
  const size_t n = keypoints->size();
  size_t i = 0;
#if CFORB_ORB_AVX2
  if (allow_avx2 && CpuHasAvx2()) {
    const int step = static_cast<int>(image.step);
    for (; i + 1 < n; i += 2) {
      cv::KeyPoint& ka = (*keypoints)[i];
      cv::KeyPoint& kb = (*keypoints)[i + 1];
      if (VectorLoadsFit(image, ka) && VectorLoadsFit(image, kb)) {
        Tensor ta, tb;
        TensorAvx2Pair(BlockOrigin(image, ka), BlockOrigin(image, kb), step, &ta, &tb);
        ka.response = HarrisResponse(ta);
        kb.response = HarrisResponse(tb);
      } else {
        ka.response = HarrisResponse(TensorOne(image, ka));
        kb.response = HarrisResponse(TensorOne(image, kb));
      }
    }
  }
#else
  (void)allow_avx2;
#endif
  for (; i < n; ++i) (*keypoints)[i].response = HarrisResponse(TensorOne(image, (*keypoints)[i]));
}

}  // namespace

void OrbCornerOptions::Check() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("OrbCornerOptions." + what);
  };
  require(max_features >= 0, "max_features must be >= 0 (0: no cap)");
  require(fast_threshold >= 1 && fast_threshold <= 255, "fast_threshold must be in [1, 255]");
  require(edge_threshold >= kMinEdgeThreshold, "edge_threshold must be >= " + std::to_string(kMinEdgeThreshold));
  require(patch_size >= 2, "patch_size must be >= 2");
}

cv::Ptr<OrbCornerDetector> OrbCornerDetector::create(const OrbCornerOptions& options) {
  return cv::makePtr<OrbCornerDetector>(options);
}

OrbCornerDetector::OrbCornerDetector(const OrbCornerOptions& options) : options_(options) { options_.Check(); }

void OrbCornerDetector::detectAndCompute(cv::InputArray image_in, cv::InputArray /*mask*/,
                                         std::vector<cv::KeyPoint>& keypoints, cv::OutputArray descriptors,
                                         bool useProvidedKeypoints) {
  if (useProvidedKeypoints || descriptors.needed()) {
    throw std::invalid_argument("OrbCornerDetector is a detector only: describe its keypoints with another Feature2D");
  }
  const cv::Mat image = image_in.getMat();
  if (image.empty() || image.type() != CV_8UC1) {
    throw std::invalid_argument("OrbCornerDetector::detect: image must be non-empty 8-bit grey");
  }
  // cv::FAST with non-maximum suppression and ORB's edge border, computed on the interior only (fast9.h).
  DetectFast9(image, options_.fast_threshold, options_.edge_threshold, &keypoints,
              options_.allow_avx2 ? Fast9Path::kAuto : Fast9Path::kSse2);
  const bool capped = options_.max_features > 0;
  if (capped) cv::KeyPointsFilter::retainBest(keypoints, 2 * options_.max_features);  // FAST ranks, Harris decides
  for (cv::KeyPoint& kp : keypoints) {
    kp.octave = 0;
    kp.size = static_cast<float>(options_.patch_size);
  }
  HarrisResponses(image, options_.allow_avx2, &keypoints);
  if (capped) cv::KeyPointsFilter::retainBest(keypoints, options_.max_features);
}

}  // namespace cforb
