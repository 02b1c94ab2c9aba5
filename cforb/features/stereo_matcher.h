#pragma once
// Left-right matching of one rectified stereo pair under the paper's two geometric constraints (section IV-A-3):
// vertical, |v_l - v_r| <= max_vertical_px (rectified rows), and horizontal, min <= u_l - u_r <= max disparity.
// Only candidates inside that band are visited: the right features are sorted by row and the band's rows found
// by binary search, so the cost is (#left x band population), not all pairs.
#include <cmath>
#include <vector>

#include "cforb/features/descriptor_distance.h"
#include "cforb/features/feature_extractor.h"
#include "cforb/features/worker.h"

namespace cforb {

struct StereoMatchOptions {
  double max_vertical_px = 2.0;  // KITTI is rectified to < 1 px; pyramid keypoints add about 1 px of jitter
  double min_disparity = 0.0;    // px; 0 keeps points at infinity (useful for rotation)
  double max_disparity = 150.0;  // px; KITTI f*b = 380 px*m, so 150 px is 2.5 m, nearer than any road scene point
  // Acceptance tests, measured in docs/frontend.md.
  double max_distance_fraction = 0.25;  // best distance <= this fraction of the descriptor bits
  double ratio = 1.0;                   // best < ratio * second best; 1.0 disables the ratio test
  bool mutual = true;                   // the left feature must also be the best for its right partner (in band)
  // Sub-pixel disparity: SAD of (2 h + 1)^2 patches along the left row at integer disparities around the match,
  // then a parabola through the minimum and its neighbours (as libviso2 refines its matches). 0 disables.
  int subpixel_half_window = 3;

  void Check() const;
};

struct StereoMatch {
  int left = -1;   // index into the left FeatureSet
  int right = -1;  // index into the right FeatureSet
  int distance = 0;
  // u_left - u_right, refined by RefineDisparities(). The right observation of the match is taken as
  // (u_left - disparity, v_left): on rectified rows this removes the right detector's jitter.
  float disparity = 0.f;

  cv::Point2f RightPoint(const FeatureSet& left_features) const {
    const cv::Point2f& l = left_features.keypoints[left].pt;
    return {l.x - disparity, l.y};
  }
};

// One stereo pair with its matches, as kept between frames.
struct StereoFeatures {
  FeatureSet left;
  FeatureSet right;
  std::vector<StereoMatch> matches;  // in increasing `left` order
};

// Sub-pixel position in `cur_image` of the (2h + 1)^2 patch around `prev_point` in `prev_image`: the SAD minimum
// within +-1 px of `cur_point` (integer positions), refined by a parabola along u and along v. `cur_point` is
// returned unchanged when a patch leaves an image or the cost has no curvature; h = 0 disables the refinement.
cv::Point2f RefineTemporalMatch(const cv::Mat& prev_image, const cv::Mat& cur_image, const cv::Point2f& prev_point,
                                const cv::Point2f& cur_point, int h);

// Sum of absolute differences between the (2h + 1)^2 patches centred at (ua, va) in image_a and (ub, vb) in
// image_b (8-bit, both patches inside their images); the sub-pixel steps' cost.
int PatchSad(const cv::Mat& image_a, const cv::Mat& image_b, int ua, int va, int ub, int vb, int h);

// True when (left, right) obeys both constraints. Inline: the band search calls it for every candidate.
inline bool InStereoBand(const cv::Point2f& left, const cv::Point2f& right, const StereoMatchOptions& options) {
  const double disparity = left.x - right.x;
  return std::abs(left.y - right.y) <= options.max_vertical_px && disparity >= options.min_disparity &&
         disparity <= options.max_disparity;
}

// Best band match of every left feature that passes the acceptance tests; equal distances go to the lower right
// index, so the result does not depend on the search order. With a `worker`, the upper half of the left features
// is searched on it (same result).
std::vector<StereoMatch> MatchStereo(const FeatureSet& left, const FeatureSet& right, const DescriptorDistance& distance,
                                     const StereoMatchOptions& options, BackgroundWorker* worker = nullptr);

// Replaces each match's disparity by the sub-pixel SAD minimum within +-1 px of it (kept when the minimum lies
// on the search edge, the patch leaves an image, or the result would leave the disparity band).
void RefineDisparities(const cv::Mat& left_image, const cv::Mat& right_image, const FeatureSet& left,
                       const StereoMatchOptions& options, std::vector<StereoMatch>* matches,
                       BackgroundWorker* worker = nullptr);

}  // namespace cforb
