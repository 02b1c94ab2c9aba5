#include "solvers/gauss_newton_ransac.h"

#include <Eigen/Cholesky>
#include <chrono>
#include <stdexcept>
#include <string>

#include "solvers/ransac.h"
#include "solvers/stereo_geometry.h"

namespace cforb {
namespace {

void Require(bool condition, const std::string& what) { RequireOption(condition, "GaussNewtonRansacOptions", what); }

// 0.5 * sum |r|^2 over the points in front; also the normal equations when asked.
int Linearize(const StereoRig& rig, const Correspondences& correspondences, const std::vector<int>& indices,
              const Eigen::Isometry3d& cur_from_prev, double* cost, Eigen::Matrix<double, 6, 6>* jtj,
              Eigen::Matrix<double, 6, 1>* jtr) {
  *cost = 0.0;
  if (jtj != nullptr) {
    jtj->setZero();
    jtr->setZero();
  }
  int used = 0;
  Vector4d r;
  Matrix46d j;
  for (int i : indices) {
    if (!StereoResidual(rig, cur_from_prev, correspondences[i], &r, jtj != nullptr ? &j : nullptr)) continue;
    ++used;
    *cost += 0.5 * r.squaredNorm();
    if (jtj != nullptr) {
      jtj->noalias() += j.transpose() * j;
      jtr->noalias() += j.transpose() * r;
    }
  }
  return used;
}

}  // namespace

void GaussNewtonRansacOptions::Check() const {
  CheckRansacFields(*this, "GaussNewtonRansacOptions");
  Require(minimal_max_iterations >= 1 && refine_max_iterations >= 1, "GN iteration limits must be >= 1");
  Require(minimal_step_tolerance > 0.0 && refine_step_tolerance > 0.0, "step tolerances must be > 0");
  Require(reselect_rounds >= 0, "reselect_rounds must be >= 0");
}

GaussNewtonSummary GaussNewtonRefine(const StereoRig& rig, const Correspondences& correspondences,
                                     const std::vector<int>& indices, int max_iterations, double step_tolerance,
                                     Eigen::Isometry3d* cur_from_prev) {
  GaussNewtonSummary summary;
  Eigen::Matrix<double, 6, 6> jtj;
  Eigen::Matrix<double, 6, 1> jtr;
  for (summary.iterations = 0; summary.iterations < max_iterations;) {
    if (Linearize(rig, correspondences, indices, *cur_from_prev, &summary.cost, &jtj, &jtr) < 3) return summary;
    const Eigen::Matrix<double, 6, 1> delta = jtj.ldlt().solve(-jtr);
    if (!delta.allFinite()) return summary;
    *cur_from_prev = ApplyIncrement(delta, *cur_from_prev);
    ++summary.iterations;
    if (delta.norm() < step_tolerance) {
      summary.converged = true;
      break;
    }
  }
  Linearize(rig, correspondences, indices, *cur_from_prev, &summary.cost, nullptr, nullptr);
  return summary;
}

GaussNewtonRansac::GaussNewtonRansac(const GaussNewtonRansacOptions& options) : options_(options) { options_.Check(); }

PoseSolverResult GaussNewtonRansac::Solve(const StereoRig& rig, const Correspondences& correspondences,
                                          const std::optional<Eigen::Isometry3d>& prior_cur_from_prev) {
  const auto start = std::chrono::steady_clock::now();
  CheckRig(rig);
  const RansacSettings settings = RansacSettingsOf(options_);

  // libviso2 starts every minimal solve from zero motion; a prior is a better start when there is one.
  const Eigen::Isometry3d start_pose = prior_cur_from_prev.value_or(Eigen::Isometry3d::Identity());
  const MinimalSolver minimal = [&](const MinimalSample& sample, Eigen::Isometry3d* cur_from_prev) {
    *cur_from_prev = start_pose;
    return GaussNewtonRefine(rig, correspondences, {sample[0], sample[1], sample[2]}, options_.minimal_max_iterations,
                             options_.minimal_step_tolerance, cur_from_prev)
        .converged;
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
  GaussNewtonSummary summary;
  for (int round = 0; round <= options_.reselect_rounds; ++round) {
    summary = GaussNewtonRefine(rig, correspondences, inliers, options_.refine_max_iterations,
                                options_.refine_step_tolerance, &cur_from_prev);
    if (!summary.converged || !IsFinite(cur_from_prev)) break;
    std::vector<int> reselected =
        FindInliers(rig, correspondences, ransac.usable, cur_from_prev, options_.inlier_threshold_px2);
    if (reselected == inliers || reselected.size() < static_cast<size_t>(options_.min_inliers)) break;
    inliers = std::move(reselected);
  }
  if (!summary.converged || !IsFinite(cur_from_prev)) {
    diagnostics.iterations = summary.iterations;
    diagnostics.ms = ElapsedMs(start);
    return MakeFailure(SolverFailure::kNoConvergence,
                       "Gauss-Newton on " + std::to_string(inliers.size()) + " inliers did not converge in " +
                           std::to_string(options_.refine_max_iterations) + " iterations",
                       correspondences.size(), diagnostics);
  }

  diagnostics.iterations = summary.iterations;
  diagnostics.final_cost = summary.cost;
  diagnostics.ms = ElapsedMs(start);
  return MakeSuccess(cur_from_prev, inliers, correspondences.size(), diagnostics);
}

}  // namespace cforb
