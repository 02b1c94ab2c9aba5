#pragma once
// The default frame-to-frame solver: RANSAC over 3-point samples with cheap hypotheses (closed-form alignment
// of the stereo-triangulated points, polished by a few Gauss-Newton steps), scored by the paper's Definition 1,
// then one refinement on the inliers with the Huber-robustified stereo reprojection residuals of
// StereoReprojectionCost, by SolveWindowLm (window_lm.h), which takes Ceres' trust-region steps, or by Ceres itself.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "solvers/correspondence.h"
#include "solvers/pose_solver.h"
#include "solvers/stereo_rig.h"

namespace cforb {

struct CeresRansacOptions {
  enum class Hypothesis {
    kClosedForm,   // align the 3 points triangulated in both frames (Umeyama), then GN on their 12 residuals
    kGaussNewton,  // libviso2's: GN on the 12 residuals from the prior (or identity)
  };
  Hypothesis hypothesis = Hypothesis::kClosedForm;
  int ransac_iterations = 200;  // an upper bound: the early exit usually stops far sooner
  double confidence = 0.999;    // early exit once this sure of an outlier-free sample; >= 1 disables it
  // Definition 1's theta in px^2 (left + right squared error): libviso2's 2 px applied to each of the 4
  // coordinates, 4 * 2^2. The prediction carries the previous frame's noise too: at sigma = 0.5 px on both
  // frames 95 % of true inliers lie below 8.6 px^2 and 99 % below 15.6 (tests/solvers, InlierThreshold test).
  double inlier_threshold_px2 = 16.0;
  int min_inliers = 6;
  int minimal_gn_iterations = 5;  // polish steps of a closed-form hypothesis (20 for kGaussNewton)
  // GN on the best hypothesis' inliers before Ceres, then re-select: cheap and lifts the inlier recall of a
  // hypothesis made from 3 noisy points.
  bool local_optimization = true;
  // Huber on the 4-vector of a point, in pixels: ~2 sigma of KITTI's sub-pixel matches, so good points keep
  // their quadratic weight and mismatches that slip under theta lose it.
  double huber_delta_px = 1.0;
  int solver_iterations = 10;
  // Ceres' relative cost-change stop for the refinement. 1e-4, not Ceres' 1e-6: the refinement starts from the
  // local optimisation's Gauss-Newton pose and took 4-6 steps to reach 1e-6 on KITTI 06; at 1e-4 CeresRansac::Solve
  // costs 31 % fewer instructions (9.4 -> 6.5 M per frame) and every shared clip's t_err moved by at most 0.03
  // points, the synthetic streets by at most 0.003 (docs/results.md, "Speed, third round: the RANSAC refinement").
  double function_tolerance = 1e-4;
  // Refine the inliers' points too, with their previous-frame observations (when the correspondences carry
  // the ones the points were triangulated from): two-view stereo BA. 29 % lower translation rms on the synthetic
  // test (4.10 -> 2.93 mm) but 4.4 times the instructions of CeresRansac::Solve on KITTI 06 (7.2 against 1.7 M per
  // frame, docs/results.md "Speed, fourth round"; several times the time with Ceres), so off: the points are
  // fixed data, as in the paper, and the solve is on the pose alone; SlidingWindowBA refines points over several
  // frames.
  bool refine_points = false;
  // The refinement by Ceres (DENSE_QR on the pose; DENSE_SCHUR with refine_points) instead of SolveWindowLm, the
  // project's Levenberg-Marquardt, which takes Ceres' steps to rounding (ceres_ransac_test: poses within 2e-15 m,
  // the same iterations). Why not Ceres: ~270 residual blocks of 4 rows on one 6-dof pose, 2-4 iterations, are
  // little arithmetic, and Ceres' per-block machinery was most of the time: on KITTI 06 (callgrind, frames 0-19,
  // one thread) ceres::Solve was 4.8 M of CeresRansac::Solve's 6.5 M instructions per frame, and building the
  // problem (an autodiff cost per inlier) half the rest; SolveWindowLm takes 0.75 M, CeresRansac::Solve 1.7 M, and
  // every KITTI clip's poses moved by at most 2e-14 m (docs/results.md, "Speed, fourth round").
  bool use_ceres = false;
  double min_depth_m = 0.1;
  double max_depth_m = 1000.0;  // farther points are treated as at infinity
  uint64_t seed = 0;

  void Check() const;  // throws std::invalid_argument
};

class CeresRansac : public PoseSolver {
 public:
  explicit CeresRansac(const CeresRansacOptions& options = CeresRansacOptions());
  PoseSolverResult Solve(const StereoRig& rig, const Correspondences& correspondences,
                         const std::optional<Eigen::Isometry3d>& prior_cur_from_prev = std::nullopt) override;

  const CeresRansacOptions& options() const { return options_; }

 private:
  CeresRansacOptions options_;
};

}  // namespace cforb
