#pragma once
// The paper's (and libviso2's) frame-to-frame solver: RANSAC over 3-point samples, each solved by Gauss-Newton
// on its 12 stereo reprojection residuals, the inlier test of Definition 1, then Gauss-Newton on all inliers.
// Six parameters (a left-multiplied rotation vector and translation), analytic Jacobian (StereoResidual()).
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <vector>

#include "solvers/correspondence.h"
#include "solvers/pose_solver.h"
#include "solvers/stereo_rig.h"

namespace cforb {

struct GaussNewtonRansacOptions {
  // libviso2's default; the paper runs 50.
  int ransac_iterations = 200;
  // The paper and libviso2 draw a fixed number of samples (1.0); below 1 the loop exits once this sure of
  // having drawn an outlier-free sample.
  double confidence = 1.0;
  // Definition 1's theta in px^2 (left + right squared error): libviso2's 2 px applied to each of the 4
  // coordinates, 4 * 2^2. The prediction carries the previous frame's noise too: at sigma = 0.5 px on both
  // frames 95 % of true inliers lie below 8.6 px^2 and 99 % below 15.6 (tests/solvers, InlierThreshold test).
  double inlier_threshold_px2 = 16.0;
  int min_inliers = 6;
  // libviso2: 20 steps per minimal solve, converged below 1e-6 (radians / metres).
  int minimal_max_iterations = 20;
  double minimal_step_tolerance = 1e-6;
  int refine_max_iterations = 50;
  double refine_step_tolerance = 1e-8;
  // Re-select the inliers with the refined pose and refine again, at most this many times.
  int reselect_rounds = 2;
  double min_depth_m = 0.1;
  double max_depth_m = 1000.0;  // farther points are treated as at infinity
  uint64_t seed = 0;

  void Check() const;  // throws std::invalid_argument
};

struct GaussNewtonSummary {
  bool converged = false;
  int iterations = 0;
  double cost = 0.0;  // 0.5 * sum of squared residuals at the returned pose (Ceres' convention)
};

// Gauss-Newton on the stereo reprojection residuals of `indices`, from and into *cur_from_prev. Points that fall
// behind the camera are skipped; fails (not converged) when fewer than 3 remain or the step is not finite.
GaussNewtonSummary GaussNewtonRefine(const StereoRig& rig, const Correspondences& correspondences,
                                     const std::vector<int>& indices, int max_iterations, double step_tolerance,
                                     Eigen::Isometry3d* cur_from_prev);

class GaussNewtonRansac : public PoseSolver {
 public:
  explicit GaussNewtonRansac(const GaussNewtonRansacOptions& options = GaussNewtonRansacOptions());
  PoseSolverResult Solve(const StereoRig& rig, const Correspondences& correspondences,
                         const std::optional<Eigen::Isometry3d>& prior_cur_from_prev = std::nullopt) override;

  const GaussNewtonRansacOptions& options() const { return options_; }

 private:
  GaussNewtonRansacOptions options_;
};

}  // namespace cforb
