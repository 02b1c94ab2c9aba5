#include "solvers/ceres_ransac.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "solvers/gauss_newton_ransac.h"
#include "solvers/ransac.h"
#include "solvers/stereo_geometry.h"
#include "solvers/stereo_reprojection_cost.h"
#include "solvers/window_lm.h"

namespace cforb {
namespace {

void Require(bool condition, const std::string& what) { RequireOption(condition, "CeresRansacOptions", what); }

bool ClosedFormHypothesis(const StereoRig& rig, const Correspondences& correspondences, const MinimalSample& sample,
                          Eigen::Isometry3d* cur_from_prev) {
  std::vector<Eigen::Vector3d> in_prev, in_cur;
  for (int i : sample) {
    Eigen::Vector3d point_in_cur;
    const StereoCorrespondence& c = correspondences[i];
    if (!TriangulateStereo(rig, c.left_in_cur, c.right_in_cur, &point_in_cur)) return false;
    in_prev.push_back(c.point_in_prev);
    in_cur.push_back(point_in_cur);
  }
  return AlignPoints(in_prev, in_cur, cur_from_prev);
}

struct Refinement {
  bool usable = false;
  int iterations = 0;
  double final_cost = 0.0;
};

// Whether the previous-frame observations are the ones the point was triangulated from (a frontend may leave
// them unset): only then may they enter the cost.
bool HasPreviousObservations(const StereoRig& rig, const StereoCorrespondence& c) {
  StereoCorrespondence in_prev = c;
  in_prev.left_in_cur = c.left_in_prev;
  in_prev.right_in_cur = c.right_in_prev;
  // Triangulation reprojects exactly except for the averaged row: 1 px^2 allows 0.7 px of vertical disparity.
  return SquaredReprojectionError(rig, Eigen::Isometry3d::Identity(), in_prev) < 1.0;
}

// Whether the refinement frees the point, constrained by its previous observations too; otherwise it is data.
bool RefinesPoint(const StereoRig& rig, const StereoCorrespondence& c, const CeresRansacOptions& options) {
  return options.refine_points && HasPreviousObservations(rig, c);
}

Refinement RefineWithCeres(const StereoRig& rig, const Correspondences& correspondences,
                           const std::vector<int>& inliers, const CeresRansacOptions& options,
                           Eigen::Isometry3d* cur_from_prev) {
  std::array<double, 7> pose = PoseToParameters(*cur_from_prev);
  std::array<double, 7> identity = {0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0};  // the previous camera, fixed
  std::vector<Eigen::Vector3d> points;
  points.reserve(inliers.size());
  ceres::HuberLoss huber(options.huber_delta_px);
  PoseManifold pose_manifold;
  ceres::Problem problem(BorrowedLossAndManifold());
  bool any_point_free = false;
  for (int i : inliers) {
    const StereoCorrespondence& c = correspondences[i];
    if (!RefinesPoint(rig, c, options)) {
      problem.AddResidualBlock(StereoReprojectionPoseCost::Create(rig, c.point_in_prev, c.left_in_cur, c.right_in_cur),
                               &huber, pose.data());
      continue;
    }
    points.push_back(c.point_in_prev);
    double* point = points.back().data();
    problem.AddResidualBlock(StereoReprojectionCost::Create(rig, c.left_in_cur, c.right_in_cur), &huber, pose.data(),
                             point);
    // Two-view stereo bundle adjustment: the point's depth noise is the largest error on the translation,
    // so let its previous observations hold it instead of trusting the triangulation.
    problem.AddResidualBlock(StereoReprojectionCost::Create(rig, c.left_in_prev, c.right_in_prev), &huber,
                             identity.data(), point);
    any_point_free = true;
  }
  problem.SetManifold(pose.data(), &pose_manifold);
  if (problem.HasParameterBlock(identity.data())) problem.SetParameterBlockConstant(identity.data());
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = any_point_free ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  solver_options.num_threads = 1;
  solver_options.max_num_iterations = options.solver_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  Refinement refinement;
  refinement.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  refinement.final_cost = summary.final_cost;
  const Eigen::Isometry3d refined = ParametersToPose(pose.data());
  refinement.usable = summary.IsSolutionUsable() && IsFinite(refined) && std::isfinite(summary.final_cost);
  if (refinement.usable) *cur_from_prev = refined;
  return refinement;
}

// RefineWithCeres' problem for SolveWindowLm, which takes Ceres' steps (window_lm.h): the world is the previous
// camera, so the refined pose is the current camera's cam_from_world; the previous camera is a constant identity
// pose, present only when free points bring their previous observations.
Refinement RefineWithWindowLm(const StereoRig& rig, const Correspondences& correspondences,
                              const std::vector<int>& inliers, const CeresRansacOptions& options,
                              Eigen::Isometry3d* cur_from_prev) {
  std::vector<char> point_free(inliers.size());
  for (size_t j = 0; j < inliers.size(); ++j) point_free[j] = RefinesPoint(rig, correspondences[inliers[j]], options);
  const bool any_point_free = std::find(point_free.begin(), point_free.end(), 1) != point_free.end();
  WindowLmProblem problem;
  if (any_point_free) {
    problem.cam_from_world.push_back(PoseToParameters(Eigen::Isometry3d::Identity()));
    problem.pose_constant.push_back(1);
  }
  const int cur = static_cast<int>(problem.cam_from_world.size());
  problem.cam_from_world.push_back(PoseToParameters(*cur_from_prev));
  problem.pose_constant.push_back(0);
  problem.point_begin.push_back(0);
  for (size_t j = 0; j < inliers.size(); ++j) {
    const StereoCorrespondence& c = correspondences[inliers[j]];
    problem.points.push_back(c.point_in_prev);
    problem.point_constant.push_back(!point_free[j]);
    problem.residuals.push_back({cur, c.left_in_cur, c.right_in_cur});
    if (point_free[j]) problem.residuals.push_back({0, c.left_in_prev, c.right_in_prev});
    problem.point_begin.push_back(static_cast<int>(problem.residuals.size()));
  }
  WindowLmOptions lm;  // Ceres' defaults but for these three
  lm.huber_delta_px = options.huber_delta_px;
  lm.max_iterations = options.solver_iterations;
  lm.function_tolerance = options.function_tolerance;
  const WindowLmSummary summary = SolveWindowLm(rig, lm, &problem);

  Refinement refinement;
  // As Ceres counts them: its initial evaluation is a successful step, unless it failed (window_lm.h).
  refinement.iterations =
      summary.num_iterations > 0 ? 1 + summary.num_successful_steps + summary.num_unsuccessful_steps : 0;
  refinement.final_cost = summary.final_cost;
  const Eigen::Isometry3d refined = ParametersToPose(problem.cam_from_world[cur].data());
  refinement.usable = summary.usable && IsFinite(refined) && std::isfinite(summary.final_cost);
  if (refinement.usable) *cur_from_prev = refined;
  return refinement;
}

}  // namespace

void CeresRansacOptions::Check() const {
  CheckRansacFields(*this, "CeresRansacOptions");
  Require(minimal_gn_iterations >= 0, "minimal_gn_iterations must be >= 0");
  Require(huber_delta_px > 0.0, "huber_delta_px must be > 0");
  Require(solver_iterations >= 1, "solver_iterations must be >= 1");
  Require(function_tolerance > 0.0 && function_tolerance < 1.0, "function_tolerance must be in (0, 1)");
}

CeresRansac::CeresRansac(const CeresRansacOptions& options) : options_(options) { options_.Check(); }

PoseSolverResult CeresRansac::Solve(const StereoRig& rig, const Correspondences& correspondences,
                                    const std::optional<Eigen::Isometry3d>& prior_cur_from_prev) {
  const auto start = std::chrono::steady_clock::now();
  CheckRig(rig);
  const RansacSettings settings = RansacSettingsOf(options_);

  const Eigen::Isometry3d start_pose = prior_cur_from_prev.value_or(Eigen::Isometry3d::Identity());
  const MinimalSolver minimal = [&](const MinimalSample& sample, Eigen::Isometry3d* cur_from_prev) {
    const std::vector<int> indices = {sample[0], sample[1], sample[2]};
    if (options_.hypothesis == CeresRansacOptions::Hypothesis::kGaussNewton) {
      *cur_from_prev = start_pose;
      return GaussNewtonRefine(rig, correspondences, indices, 20, 1e-6, cur_from_prev).converged;
    }
    if (!ClosedFormHypothesis(rig, correspondences, sample, cur_from_prev)) return false;
    // The closed form weighs the noisy depths of the current frame like the rest; a few GN steps move it to the
    // reprojection optimum of the 3 points. Not converging within them is fine: it is only a hypothesis.
    if (options_.minimal_gn_iterations > 0) {
      Eigen::Isometry3d polished = *cur_from_prev;
      GaussNewtonRefine(rig, correspondences, indices, options_.minimal_gn_iterations, 1e-6, &polished);
      if (IsFinite(polished)) *cur_from_prev = polished;
    }
    return true;
  };
  RansacOutcome ransac = RunRansac(rig, correspondences, settings, prior_cur_from_prev, minimal);
  SolverDiagnostics diagnostics;
  diagnostics.hypotheses = ransac.hypotheses;
  if (ransac.failure != SolverFailure::kNone) {
    diagnostics.ms = ElapsedMs(start);
    return MakeFailure(ransac.failure, ransac.reason, correspondences.size(), diagnostics);
  }

  Eigen::Isometry3d cur_from_prev = ransac.cur_from_prev;
  std::vector<int> inliers = ransac.inliers;
  if (options_.local_optimization) {
    Eigen::Isometry3d optimized = cur_from_prev;
    GaussNewtonRefine(rig, correspondences, inliers, 10, 1e-8, &optimized);
    if (IsFinite(optimized)) {
      std::vector<int> reselected =
          FindInliers(rig, correspondences, ransac.usable, optimized, options_.inlier_threshold_px2);
      if (reselected.size() >= inliers.size()) {
        cur_from_prev = optimized;
        inliers = std::move(reselected);
      }
    }
  }

  const Refinement refinement = options_.use_ceres
                                    ? RefineWithCeres(rig, correspondences, inliers, options_, &cur_from_prev)
                                    : RefineWithWindowLm(rig, correspondences, inliers, options_, &cur_from_prev);
  if (!refinement.usable) {
    diagnostics.iterations = refinement.iterations;
    diagnostics.ms = ElapsedMs(start);
    return MakeFailure(SolverFailure::kNoConvergence,
                       "the refinement on " + std::to_string(inliers.size()) + " inliers gave no usable solution",
                       correspondences.size(), diagnostics);
  }
  // The mask is Definition 1 under the returned pose.
  inliers = FindInliers(rig, correspondences, ransac.usable, cur_from_prev, options_.inlier_threshold_px2);

  diagnostics.iterations = refinement.iterations;
  diagnostics.final_cost = refinement.final_cost;
  diagnostics.ms = ElapsedMs(start);
  return MakeSuccess(cur_from_prev, inliers, correspondences.size(), diagnostics);
}

}  // namespace cforb
