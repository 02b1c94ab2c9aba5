#pragma once
// Synthetic stereo problems for the solver tests and benchmarks: a KITTI-like rig, points 5-50 m in front,
// correspondences whose 3-D points are triangulated from noisy previous-frame observations (as in real use).
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "solvers/correspondence.h"
#include "solvers/sliding_window_ba.h"
#include "solvers/stereo_rig.h"

namespace cforb::testing {

// KITTI odometry sequence 00's rectified cam0/cam1.
StereoRig KittiRig();
constexpr double kImageWidth = 1241.0;
constexpr double kImageHeight = 376.0;

// 1 m forward with ~1.2 deg of rotation and a little sideways drift: a typical KITTI frame-to-frame motion.
Eigen::Isometry3d KittiLikeCurFromPrev();

struct SyntheticOptions {
  int num_points = 300;
  double outlier_ratio = 0.0;
  double noise_px = 0.5;  // sigma on every observed coordinate, previous and current frame
  double min_depth_m = 5.0;
  double max_depth_m = 50.0;
  uint64_t seed = 1;
};

struct SyntheticProblem {
  StereoRig rig;
  Eigen::Isometry3d cur_from_prev = Eigen::Isometry3d::Identity();
  Correspondences correspondences;
  std::vector<bool> is_inlier;  // ground truth
};

SyntheticProblem MakeSyntheticProblem(const SyntheticOptions& options,
                                      const Eigen::Isometry3d& cur_from_prev = KittiLikeCurFromPrev());

// Angle of R_a^T R_b in degrees.
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// A drive of `num_frames` left-camera poses (1 m forward per frame, gentle yaw and pitch) through a field of
// points, with noisy stereo observations of every point seen 5-50 m in front of a frame, track id = point id.
struct SyntheticSequence {
  StereoRig rig;
  std::vector<Eigen::Isometry3d> world_from_cam;             // ground truth
  std::vector<std::vector<WindowObservation>> observations;  // per frame
};
SyntheticSequence MakeSyntheticSequence(int num_frames, int num_world_points, double noise_px, uint64_t seed);

// Frame-to-frame correspondences between frames a and b of a sequence (points triangulated from frame a).
Correspondences CorrespondencesBetween(const SyntheticSequence& sequence, int a, int b);

}  // namespace cforb::testing
