#pragma once
// Circular matching (paper section IV-B, figure 4; a variation of StereoScan's, Geiger et al. 2011): a current
// stereo match (l_c, r_c) is kept only when the loop l_c -> best previous-left l_p (inside a square window) ->
// its stored stereo partner r_p -> best current-right (inside a window) closes on r_c.
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "cforb/features/descriptor_distance.h"
#include "cforb/features/stereo_matcher.h"
#include "solvers/stereo_rig.h"

namespace cforb {

struct CircularMatchOptions {
  // Half-sizes (px) of the square windows without a motion prediction, centred on the feature's own position.
  // KITTI 06 moves up to 1.2 m per frame, which shifts near points by about 100 px at the image sides; 60-160 px
  // gave the same counts and precision within 1 % on KITTI 06 and the synthetic street (docs/frontend.md).
  double prev_left_window_half = 90.0;
  double cur_right_window_half = 90.0;
  // With a prediction, the windows are centred on the predicted positions. Not smaller than 45 px: a constant-
  // velocity prediction is off by 20+ px at speed changes, and in small windows the ratio test loses its power
  // (fewer look-alike candidates to compare with), which cost 1 % precision on the synthetic street at 15-30 px.
  bool use_motion_prediction = true;
  double predicted_window_half = 45.0;
  double max_distance_fraction = 0.25;  // temporal matches farther than this fraction of the bits are refused
  // Best < ratio * second best inside each window. A repeated texture gives near-equal candidates whose loop may
  // close by chance; refusing ambiguous windows removed most gross errors (docs/frontend.md).
  double ratio = 0.8;
  // Sub-pixel temporal match: the current left position of each closed loop is refined by SAD of the previous
  // left patch ((2 h + 1)^2) on a 5x5 grid plus a parabola along u and v (RefineTemporalMatch), as libviso2 refines
  // its matches; 0 keeps FAST's integer pixels. Off by default: with h = 3 frame-to-frame r_err on KITTI 06 drops
  // from 0.0200 to 0.0182 deg/m but t_err rises from 0.748 to 0.773 % and the window's r_err from 0.0178 to 0.0190
  // (docs/bias.md), so the numbers do not support it as a default.
  int subpixel_half_window = 0;

  void Check() const;
};

struct CircularMatch {
  int cur = -1;   // index into the current StereoFeatures::matches
  int prev = -1;  // index into the previous StereoFeatures::matches
};

// Loops closed between `prev` and `cur`, at most one per previous match (the lowest current-left distance wins),
// ordered by `cur`. `cur_from_prev` is used only with options.use_motion_prediction. With a `worker`, the loops of
// the upper half of the current matches are searched on it (same result).
std::vector<CircularMatch> MatchCircular(const StereoFeatures& prev, const StereoFeatures& cur, const StereoRig& rig,
                                         const cv::Size& image_size, const DescriptorDistance& distance,
                                         const CircularMatchOptions& options,
                                         const std::optional<Eigen::Isometry3d>& cur_from_prev = std::nullopt,
                                         BackgroundWorker* worker = nullptr);

// Point of a stereo match in its left camera: Z = f*b/d. Requires d > 0.
Eigen::Vector3d TriangulateStereo(const StereoRig& rig, const cv::Point2f& left, const cv::Point2f& right);

}  // namespace cforb
