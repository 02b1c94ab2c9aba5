#include "cforb/features/stereo_matcher.h"

#include "cforb/features/feature_grid.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace cforb {
namespace {

struct Best {
  int index = -1;
  int distance = kNoMatch;
  int second = kNoMatch;

  void Offer(int candidate, int d) {
    if (d < distance || (d == distance && candidate < index)) {
      second = distance;
      distance = d;
      index = candidate;
    } else if (d < second) {
      second = d;
    }
  }
};

}  // namespace

void StereoMatchOptions::Check() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("StereoMatchOptions.") + what);
  };
  require(std::isfinite(max_vertical_px) && max_vertical_px >= 0.0, "max_vertical_px must be finite and >= 0");
  require(std::isfinite(min_disparity) && min_disparity >= 0.0, "min_disparity must be finite and >= 0");
  require(std::isfinite(max_disparity) && max_disparity >= min_disparity, "max_disparity must be >= min_disparity");
  require(max_distance_fraction > 0.0 && max_distance_fraction <= 1.0, "max_distance_fraction must be in (0, 1]");
  require(ratio > 0.0 && ratio <= 1.0, "ratio must be in (0, 1] (1 disables the ratio test)");
  require(subpixel_half_window >= 0 && subpixel_half_window <= 10, "subpixel_half_window must be in [0, 10]");
}

namespace {

#if defined(__SSE2__)
// The patch rows as 8-byte loads with the bytes past 2h + 1 masked off, summed by _mm_sad_epu8: the same integer
// sum. For h <= 3 (the default sub-pixel windows) when both 8-byte rows stay inside their image rows.
bool SadFitsEightBytes(const cv::Mat& image_a, const cv::Mat& image_b, int ua, int ub, int h) {
  return h <= 3 && ua - h + 8 <= image_a.cols && ub - h + 8 <= image_b.cols;
}

int SadEightBytes(const cv::Mat& image_a, const cv::Mat& image_b, int ua, int va, int ub, int vb, int h) {
  const __m128i mask = _mm_srli_epi64(_mm_set1_epi64x(-1), 8 * (8 - (2 * h + 1)));
  __m128i sum = _mm_setzero_si128();
  for (int dy = -h; dy <= h; ++dy) {
    const __m128i a = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(image_a.ptr<uint8_t>(va + dy) + ua - h));
    const __m128i b = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(image_b.ptr<uint8_t>(vb + dy) + ub - h));
    sum = _mm_add_epi64(sum, _mm_sad_epu8(_mm_and_si128(a, mask), _mm_and_si128(b, mask)));
  }
  return _mm_cvtsi128_si32(sum);
}
#endif

}  // namespace

int PatchSad(const cv::Mat& image_a, const cv::Mat& image_b, int ua, int va, int ub, int vb, int h) {
#if defined(__SSE2__)
  if (SadFitsEightBytes(image_a, image_b, ua, ub, h)) return SadEightBytes(image_a, image_b, ua, va, ub, vb, h);
#endif
  int sum = 0;
  for (int dy = -h; dy <= h; ++dy) {
    const uint8_t* a = image_a.ptr<uint8_t>(va + dy) + ua - h;
    const uint8_t* b = image_b.ptr<uint8_t>(vb + dy) + ub - h;
    for (int dx = 0; dx <= 2 * h; ++dx) sum += std::abs(static_cast<int>(a[dx]) - static_cast<int>(b[dx]));
  }
  return sum;
}

namespace {

int Sad(const cv::Mat& image_a, const cv::Mat& image_b, int ua, int va, int ub, int vb, int h) {
  return PatchSad(image_a, image_b, ua, va, ub, vb, h);
}

int Sad(const cv::Mat& left, const cv::Mat& right, int ul, int ur, int v, int h) {
  return PatchSad(left, right, ul, v, ur, v, h);
}

bool PatchInside(const cv::Mat& image, int u, int v, int reach) {
  return u - reach >= 0 && v - reach >= 0 && u + reach < image.cols && v + reach < image.rows;
}

// Vertex of the parabola through (-1, c_minus), (0, c0), (1, c_plus), in [-0.5, 0.5]; nullopt without curvature.
std::optional<double> ParabolaVertex(double c_minus, double c0, double c_plus) {
  const double curvature = c_minus - 2.0 * c0 + c_plus;
  if (curvature <= 0.0) return std::nullopt;
  return 0.5 * (c_minus - c_plus) / curvature;
}

// Below this many items per half, a second thread costs more than it saves.
constexpr int kMinItemsPerHalf = 64;

void RefineRange(const cv::Mat& left_image, const cv::Mat& right_image, const FeatureSet& left,
                 const StereoMatchOptions& options, StereoMatch* begin, StereoMatch* end);

}  // namespace

void RefineDisparities(const cv::Mat& left_image, const cv::Mat& right_image, const FeatureSet& left,
                       const StereoMatchOptions& options, std::vector<StereoMatch>* matches,
                       BackgroundWorker* worker) {
  const int h = options.subpixel_half_window;
  if (h == 0) return;
  // Each match is refined on its own, so the halves may run on two threads.
  SplitInTwo(worker, static_cast<int>(matches->size()), kMinItemsPerHalf, [&](int begin, int end) {
    RefineRange(left_image, right_image, left, options, matches->data() + begin, matches->data() + end);
  });
}

namespace {

void RefineRange(const cv::Mat& left_image, const cv::Mat& right_image, const FeatureSet& left,
                 const StereoMatchOptions& options, StereoMatch* begin, StereoMatch* end) {
  const int h = options.subpixel_half_window;
  // Costs at d - 2 .. d + 2 so the parabola can use the neighbours of a minimum found at d +- 1.
  constexpr int kReach = 2;
  for (StereoMatch* it = begin; it != end; ++it) {
    StereoMatch& m = *it;
    const int ul = static_cast<int>(std::lround(left.keypoints[m.left].pt.x));
    const int v = static_cast<int>(std::lround(left.keypoints[m.left].pt.y));
    const int d0 = static_cast<int>(std::lround(m.disparity));
    if (v - h < 0 || v + h >= left_image.rows || ul - h < 0 || ul + h >= left_image.cols) continue;
    if (ul - d0 - kReach - h < 0 || ul - d0 + kReach + h >= right_image.cols) continue;
    int cost[2 * kReach + 1];
    for (int k = -kReach; k <= kReach; ++k) cost[k + kReach] = Sad(left_image, right_image, ul, ul - d0 - k, v, h);
    int best = 1;  // the minimum over d0 - 1 .. d0 + 1, so both neighbours exist
    for (int k = 2; k <= 3; ++k) {
      if (cost[k] < cost[best]) best = k;
    }
    const std::optional<double> offset = ParabolaVertex(cost[best - 1], cost[best], cost[best + 1]);
    if (!offset) continue;  // flat or no minimum: texture too weak to refine
    const double refined = (left.keypoints[m.left].pt.x - ul) + d0 + (best - kReach) + *offset;
    if (refined < options.min_disparity || refined > options.max_disparity) continue;
    m.disparity = static_cast<float>(refined);
  }
}

}  // namespace

cv::Point2f RefineTemporalMatch(const cv::Mat& prev_image, const cv::Mat& cur_image, const cv::Point2f& prev_point,
                                const cv::Point2f& cur_point, int h) {
  if (h == 0) return cur_point;
  const int up = static_cast<int>(std::lround(prev_point.x)), vp = static_cast<int>(std::lround(prev_point.y));
  const int uc = static_cast<int>(std::lround(cur_point.x)), vc = static_cast<int>(std::lround(cur_point.y));
  // Costs on a 5x5 grid so that a minimum at +-1 still has both neighbours for the parabola.
  constexpr int kReach = 2;
  if (!PatchInside(prev_image, up, vp, h) || !PatchInside(cur_image, uc, vc, h + kReach)) return cur_point;
  int cost[2 * kReach + 1][2 * kReach + 1];
  for (int dy = -kReach; dy <= kReach; ++dy) {
    for (int dx = -kReach; dx <= kReach; ++dx) {
      cost[dy + kReach][dx + kReach] = Sad(prev_image, cur_image, up, vp, uc + dx, vc + dy, h);
    }
  }
  int bx = kReach, by = kReach;  // the minimum over the inner 3x3
  for (int y = 1; y <= 3; ++y) {
    for (int x = 1; x <= 3; ++x) {
      if (cost[y][x] < cost[by][bx]) bx = x, by = y;
    }
  }
  const std::optional<double> ox = ParabolaVertex(cost[by][bx - 1], cost[by][bx], cost[by][bx + 1]);
  const std::optional<double> oy = ParabolaVertex(cost[by - 1][bx], cost[by][bx], cost[by + 1][bx]);
  if (!ox || !oy) return cur_point;
  // Relative to the previous patch's integer centre: the refined point is where that pixel moved.
  return {static_cast<float>(uc + (bx - kReach) + *ox + (prev_point.x - up)),
          static_cast<float>(vc + (by - kReach) + *oy + (prev_point.y - vp))};
}

namespace {

// The right features in one-pixel rows, each row sorted by u, for the band searches: a left feature visits only
// the rows within max_vertical_px and, in each, only the u range its disparity limits allow (about a tenth of
// the band on KITTI; scanning the whole band was most of the matcher's instructions).
class BandIndex {
 public:
  explicit BandIndex(const FeatureSet& right) {
    const int n = static_cast<int>(right.keypoints.size());
    float max_y = 0.0f;
    for (const cv::KeyPoint& k : right.keypoints) max_y = std::max(max_y, k.pt.y);
    num_rows_ = RowCount(max_y);
    row_start_.assign(num_rows_ + 1, 0);
    for (const cv::KeyPoint& k : right.keypoints) ++row_start_[Row(k.pt.y) + 1];
    for (int row = 0; row < num_rows_; ++row) row_start_[row + 1] += row_start_[row];
    std::vector<int> fill(row_start_.begin(), row_start_.end() - 1);
    ids_.resize(n);
    for (int r = 0; r < n; ++r) ids_[fill[Row(right.keypoints[r].pt.y)]++] = r;
    us_.resize(n);
    for (int row = 0; row < num_rows_; ++row) {
      const auto begin = ids_.begin() + row_start_[row], end = ids_.begin() + row_start_[row + 1];
      std::sort(begin, end, [&](int a, int b) { return right.keypoints[a].pt.x < right.keypoints[b].pt.x; });
    }
    for (int k = 0; k < n; ++k) us_[k] = right.keypoints[ids_[k]].pt.x;
  }

  // Calls visit(r) for the right features in rows [y_lo, y_hi] (clamped to the index) with u in [u_lo, u_hi]; a
  // superset of the band when the bounds are widened by a hair, which the caller's exact test then decides.
  template <typename Visit>
  CFORB_ALWAYS_INLINE void ForEach(double y_lo, double y_hi, float u_lo, float u_hi, Visit&& visit) const {
    for (int row = Row(y_lo), last = Row(y_hi); row <= last; ++row) {
      const float* end = us_.data() + row_start_[row + 1];
      for (const float* u = std::lower_bound(us_.data() + row_start_[row], end, u_lo); u != end && *u <= u_hi; ++u) {
        visit(ids_[u - us_.data()]);
      }
    }
  }

 private:
  static int RowCount(float max_y) { return static_cast<int>(std::floor(std::clamp(max_y, 0.0f, 1e6f))) + 1; }
  int Row(double y) const { return ClampedCell(y, 1, num_rows_); }

  int num_rows_ = 1;
  std::vector<int> row_start_;
  std::vector<int> ids_;
  std::vector<float> us_;
};

// The largest distance at which a pair can still change the match of its left feature or the mutual check of its
// right one: the left's best (its second when a ratio test reads it) and the right's best, none beyond the
// acceptance limit, since a pair farther than `relevant` can neither be accepted nor fail an accepted best's
// ratio test. A farther pair's distance is abandoned early (DescriptorDistance::WithBound).
struct PairBound {
  bool uses_second;
  int relevant;

  int Of(const Best& left, const Best& right) const {
    const int left_bound = uses_second ? left.second : left.distance;
    return std::min(relevant, std::max(left_bound, right.distance));
  }
};

// Offers every in-band pair of the left features [begin, end) to both sides' bests. Every pair is visited once,
// so the right side's best (for the mutual check) comes for free.
template <typename Pop>
CFORB_ALWAYS_INLINE void OfferBandPairs(const FeatureSet& left, const FeatureSet& right, const BandIndex& index,
                                        const DescriptorDistance& distance, const StereoMatchOptions& options,
                                        const PairBound& bound, int begin, int end, Best* best_of_left,
                                        Best* best_of_right) {
  // The ranges are widened by a hair; InStereoBand() then decides exactly, as a brute-force search would.
  constexpr double kSlack = 1e-3;
  const double row_reach = options.max_vertical_px + kSlack;
  for (int l = begin; l < end; ++l) {
    const cv::Point2f& pl = left.keypoints[l].pt;
    const uint8_t* dl = left.descriptors.ptr<uint8_t>(l);
    const float u_lo = static_cast<float>(pl.x - options.max_disparity - kSlack);
    const float u_hi = static_cast<float>(pl.x - options.min_disparity + kSlack);
    index.ForEach(pl.y - row_reach, pl.y + row_reach, u_lo, u_hi, [&](int r) {
      if (!InStereoBand(pl, right.keypoints[r].pt, options)) return;
      const int d = distance.WithBound<Pop>(dl, right.descriptors.ptr<uint8_t>(r),
                                            bound.Of(best_of_left[l], best_of_right[r]));
      if (d == kNoMatch) return;
      best_of_left[l].Offer(r, d);
      best_of_right[r].Offer(l, d);
    });
  }
}

// The same with the POPCNT instruction (call only when HasPopcntInstruction()).
void OfferBandPairsPopcnt(const FeatureSet& left, const FeatureSet& right, const BandIndex& index,
                          const DescriptorDistance& distance, const StereoMatchOptions& options,
                          const PairBound& bound, int begin, int end, Best* best_of_left, Best* best_of_right) {
  OfferBandPairs<HardwarePopCount>(left, right, index, distance, options, bound, begin, end, best_of_left,
                                   best_of_right);
}

}  // namespace

std::vector<StereoMatch> MatchStereo(const FeatureSet& left, const FeatureSet& right, const DescriptorDistance& distance,
                                     const StereoMatchOptions& options, BackgroundWorker* worker) {
  options.Check();
  const int num_left = static_cast<int>(left.keypoints.size());
  const int num_right = static_cast<int>(right.keypoints.size());
  const BandIndex index(right);
  const int max_distance = static_cast<int>(options.max_distance_fraction * distance.Bits());
  const bool ratio_test = options.ratio < 1.0;
  const PairBound bound{ratio_test, ratio_test ? RatioBound(max_distance, options.ratio) : max_distance};
  std::vector<Best> best_of_left(num_left);
  std::vector<Best> best_of_right(num_right);
  std::vector<Best> upper_best_of_right;  // the upper half's right bests when it runs on the worker
  auto offer = [&](int begin, int end) {
    Best* right_bests = begin == 0 ? best_of_right.data() : upper_best_of_right.data();
    if (HasPopcntInstruction()) {
      OfferBandPairsPopcnt(left, right, index, distance, options, bound, begin, end, best_of_left.data(),
                           right_bests);
    } else {
      OfferBandPairs<SwarPopCount>(left, right, index, distance, options, bound, begin, end, best_of_left.data(),
                                   right_bests);
    }
  };
  const bool split = worker != nullptr && num_left >= 2 * kMinItemsPerHalf;
  if (split) upper_best_of_right.resize(num_right);
  SplitInTwo(split ? worker : nullptr, num_left, kMinItemsPerHalf, offer);
  if (split) {
    // A right feature's best is the lowest (distance, left index) over both halves, as one pass would find.
    for (int r = 0; r < num_right; ++r) {
      const Best& upper = upper_best_of_right[r];
      Best& lower = best_of_right[r];
      if (upper.index >= 0 && (upper.distance < lower.distance ||
                               (upper.distance == lower.distance && upper.index < lower.index))) {
        lower = upper;
      }
    }
  }

  std::vector<StereoMatch> matches;
  for (int l = 0; l < num_left; ++l) {
    const Best& b = best_of_left[l];
    if (b.index < 0 || b.distance > max_distance) continue;
    if (options.ratio < 1.0 && b.second != kNoMatch && b.distance >= options.ratio * b.second) continue;
    if (options.mutual && best_of_right[b.index].index != l) continue;
    matches.push_back({l, b.index, b.distance, left.keypoints[l].pt.x - right.keypoints[b.index].pt.x});
  }
  return matches;
}

}  // namespace cforb
