#include "cforb/features/stereo_matcher.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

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

// Sum of absolute differences between the patch at (ul, v) in the left image and at (ur, v) in the right image.
int Sad(const cv::Mat& left, const cv::Mat& right, int ul, int ur, int v, int h) {
  int sum = 0;
  for (int dy = -h; dy <= h; ++dy) {
    const uint8_t* a = left.ptr<uint8_t>(v + dy) + ul - h;
    const uint8_t* b = right.ptr<uint8_t>(v + dy) + ur - h;
    for (int dx = 0; dx <= 2 * h; ++dx) sum += std::abs(static_cast<int>(a[dx]) - static_cast<int>(b[dx]));
  }
  return sum;
}

}  // namespace

void RefineDisparities(const cv::Mat& left_image, const cv::Mat& right_image, const FeatureSet& left,
                       const StereoMatchOptions& options, std::vector<StereoMatch>* matches) {
  const int h = options.subpixel_half_window;
  if (h == 0) return;
  // Costs at d - 2 .. d + 2 so the parabola can use the neighbours of a minimum found at d +- 1.
  constexpr int kReach = 2;
  for (StereoMatch& m : *matches) {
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
    const double c_minus = cost[best - 1], c0 = cost[best], c_plus = cost[best + 1];
    const double curvature = c_minus - 2.0 * c0 + c_plus;
    if (curvature <= 0.0) continue;  // flat or no minimum: texture too weak to refine
    const double offset = 0.5 * (c_minus - c_plus) / curvature;  // vertex of the parabola, in [-0.5, 0.5]
    const double refined = (left.keypoints[m.left].pt.x - ul) + d0 + (best - kReach) + offset;
    if (refined < options.min_disparity || refined > options.max_disparity) continue;
    m.disparity = static_cast<float>(refined);
  }
}

bool InStereoBand(const cv::Point2f& left, const cv::Point2f& right, const StereoMatchOptions& options) {
  const double disparity = left.x - right.x;
  return std::abs(left.y - right.y) <= options.max_vertical_px && disparity >= options.min_disparity &&
         disparity <= options.max_disparity;
}

std::vector<StereoMatch> MatchStereo(const FeatureSet& left, const FeatureSet& right, const DescriptorDistance& distance,
                                     const StereoMatchOptions& options) {
  options.Check();
  const int num_left = static_cast<int>(left.keypoints.size());
  const int num_right = static_cast<int>(right.keypoints.size());
  std::vector<int> right_by_row(num_right);
  std::iota(right_by_row.begin(), right_by_row.end(), 0);
  std::stable_sort(right_by_row.begin(), right_by_row.end(),
                   [&](int a, int b) { return right.keypoints[a].pt.y < right.keypoints[b].pt.y; });
  std::vector<float> rows(num_right);
  for (int k = 0; k < num_right; ++k) rows[k] = right.keypoints[right_by_row[k]].pt.y;

  // Every in-band pair is visited once, so the right side's best (for the mutual check) comes for free.
  std::vector<Best> best_of_left(num_left);
  std::vector<Best> best_of_right(num_right);
  for (int l = 0; l < num_left; ++l) {
    const cv::Point2f& pl = left.keypoints[l].pt;
    const uint8_t* dl = left.descriptors.ptr<uint8_t>(l);
    // The row range is widened by a hair; InStereoBand() then decides exactly, as a brute-force search would.
    const double slack = options.max_vertical_px + 1e-3;
    auto it = std::lower_bound(rows.begin(), rows.end(), static_cast<float>(pl.y - slack));
    for (int k = static_cast<int>(it - rows.begin()); k < num_right && rows[k] <= pl.y + slack; ++k) {
      const int r = right_by_row[k];
      if (!InStereoBand(pl, right.keypoints[r].pt, options)) continue;
      const int d = distance(dl, right.descriptors.ptr<uint8_t>(r));
      if (d == kNoMatch) continue;
      best_of_left[l].Offer(r, d);
      best_of_right[r].Offer(l, d);
    }
  }

  const int max_distance = static_cast<int>(options.max_distance_fraction * distance.Bits());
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
