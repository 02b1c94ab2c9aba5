#include "solvers/ransac.h"

#include <cmath>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>

#include "solvers/stereo_geometry.h"

namespace cforb {
namespace {

enum class PointClass { kUsable, kInvalid, kBehind, kAtInfinity };

PointClass Classify(const StereoCorrespondence& c, const RansacSettings& settings) {
  const Eigen::Vector3d& p = c.point_in_prev;
  if (p.hasNaN() || !c.left_in_cur.allFinite() || !c.right_in_cur.allFinite()) return PointClass::kInvalid;
  if (!(p.z() > settings.min_depth_m)) return PointClass::kBehind;
  if (!p.allFinite() || p.z() > settings.max_depth_m) return PointClass::kAtInfinity;
  return PointClass::kUsable;
}

// Standard RANSAC bound (Fischler & Bolles; Hartley & Zisserman eq. 4.18): samples needed to draw one
// outlier-free 3-point sample with probability `confidence` at inlier ratio `w`.
int NeededIterations(double inlier_ratio, double confidence, int max_iterations) {
  if (confidence >= 1.0) return max_iterations;
  const double p_good = std::pow(inlier_ratio, 3);
  if (p_good >= 1.0) return 1;
  if (p_good <= 0.0) return max_iterations;
  const double needed = std::log(1.0 - confidence) / std::log(1.0 - p_good);
  return needed >= max_iterations ? max_iterations : static_cast<int>(std::ceil(needed));
}

// Screens the input; on failure fills outcome->failure and returns false.
bool Screen(const Correspondences& correspondences, const RansacSettings& settings, RansacOutcome* outcome) {
  const int n = static_cast<int>(correspondences.size());
  if (n < 3) {
    outcome->failure = SolverFailure::kTooFewPoints;
    outcome->reason = std::to_string(n) + " correspondences, a pose needs at least 3";
    return false;
  }
  int invalid = 0, behind = 0, at_infinity = 0;
  for (int i = 0; i < n; ++i) {
    switch (Classify(correspondences[i], settings)) {
      case PointClass::kUsable:
        outcome->usable.push_back(i);
        break;
      case PointClass::kInvalid:
        ++invalid;
        break;
      case PointClass::kBehind:
        ++behind;
        break;
      case PointClass::kAtInfinity:
        ++at_infinity;
        break;
    }
  }
  const int usable = static_cast<int>(outcome->usable.size());
  std::ostringstream details;
  details << usable << " of " << n << " points usable (" << behind << " behind the camera or closer than "
          << settings.min_depth_m << " m, " << at_infinity << " at infinity (farther than " << settings.max_depth_m
          << " m), " << invalid << " non-finite)";
  if (usable < 3) {
    // Points at infinity still fix a rotation but never a translation: that is degenerate geometry, not a
    // shortage of input.
    outcome->failure = at_infinity >= 3 ? SolverFailure::kDegenerate : SolverFailure::kTooFewPoints;
    outcome->reason = details.str();
    return false;
  }
  std::vector<Eigen::Vector3d> points;
  points.reserve(usable);
  for (int i : outcome->usable) points.push_back(correspondences[i].point_in_prev);
  if (AreCollinear(points)) {
    outcome->failure = SolverFailure::kDegenerate;
    outcome->reason = "all " + std::to_string(usable) + " usable points are collinear";
    return false;
  }
  return true;
}

bool IsDegenerateSample(const Correspondences& correspondences, const MinimalSample& sample) {
  // A sample on a line leaves the rotation about it free; 1e-2 (~0.6 deg) rejects the near-collinear ones too,
  // whose hypotheses would be noise.
  return AreCollinear({correspondences[sample[0]].point_in_prev, correspondences[sample[1]].point_in_prev,
                       correspondences[sample[2]].point_in_prev},
                      1e-2);
}

}  // namespace

void CheckRig(const StereoRig& rig) {
  if (!rig.IsValid()) throw std::invalid_argument("StereoRig: f and baseline must be finite and > 0");
}

std::vector<int> FindInliers(const StereoRig& rig, const Correspondences& correspondences,
                             const std::vector<int>& candidates, const Eigen::Isometry3d& cur_from_prev,
                             double inlier_threshold_px2) {
  std::vector<int> inliers;
  inliers.reserve(candidates.size());
  for (int i : candidates) {
    if (SquaredReprojectionError(rig, cur_from_prev, correspondences[i]) < inlier_threshold_px2) inliers.push_back(i);
  }
  return inliers;
}

RansacOutcome RunRansac(const StereoRig& rig, const Correspondences& correspondences, const RansacSettings& settings,
                        const std::optional<Eigen::Isometry3d>& prior, const MinimalSolver& minimal_solver) {
  RansacOutcome outcome;
  if (!Screen(correspondences, settings, &outcome)) return outcome;

  auto consider = [&](const Eigen::Isometry3d& hypothesis) {
    ++outcome.hypotheses;
    if (!IsFinite(hypothesis)) return;
    std::vector<int> inliers =
        FindInliers(rig, correspondences, outcome.usable, hypothesis, settings.inlier_threshold_px2);
    if (inliers.size() > outcome.inliers.size()) {
      outcome.inliers = std::move(inliers);
      outcome.cur_from_prev = hypothesis;
    }
  };
  const int num_usable = static_cast<int>(outcome.usable.size());
  int needed = settings.max_iterations;
  if (prior.has_value()) {
    consider(*prior);
    needed = NeededIterations(static_cast<double>(outcome.inliers.size()) / num_usable, settings.confidence,
                              settings.max_iterations);
  }

  std::mt19937_64 rng(settings.seed);
  std::uniform_int_distribution<int> pick(0, num_usable - 1);
  int solved = 0;
  for (int iteration = 0; iteration < needed; ++iteration) {
    MinimalSample sample;
    sample[0] = outcome.usable[pick(rng)];
    sample[1] = sample[0];
    while (sample[1] == sample[0]) sample[1] = outcome.usable[pick(rng)];
    sample[2] = sample[0];
    while (sample[2] == sample[0] || sample[2] == sample[1]) sample[2] = outcome.usable[pick(rng)];
    if (IsDegenerateSample(correspondences, sample)) continue;
    Eigen::Isometry3d hypothesis;
    if (!minimal_solver(sample, &hypothesis)) continue;
    ++solved;
    const size_t best_before = outcome.inliers.size();
    consider(hypothesis);
    if (outcome.inliers.size() > best_before) {
      needed = NeededIterations(static_cast<double>(outcome.inliers.size()) / num_usable, settings.confidence,
                                settings.max_iterations);
    }
  }
  if (solved == 0 && outcome.inliers.size() < static_cast<size_t>(settings.min_inliers)) {
    outcome.failure = SolverFailure::kDegenerate;
    outcome.reason = "no minimal sample of 3 points gave a pose in " + std::to_string(settings.max_iterations) +
                     " draws (near-collinear points or points behind the camera)";
    return outcome;
  }
  if (outcome.inliers.size() < static_cast<size_t>(settings.min_inliers)) {
    outcome.failure = SolverFailure::kNoConsensus;
    outcome.reason = "best hypothesis has " + std::to_string(outcome.inliers.size()) + " inliers, need " +
                     std::to_string(settings.min_inliers);
  }
  return outcome;
}

PoseSolverResult MakeFailure(SolverFailure failure, const std::string& details, size_t num_correspondences,
                             const SolverDiagnostics& diagnostics) {
  PoseSolverResult result;
  result.success = false;
  result.failure = failure;
  result.failure_reason = std::string(SolverFailureName(failure)) + ": " + details;
  result.cur_from_prev = Eigen::Isometry3d::Identity();
  result.inliers.assign(num_correspondences, false);
  result.diagnostics = diagnostics;
  return result;
}

PoseSolverResult MakeSuccess(const Eigen::Isometry3d& cur_from_prev, const std::vector<int>& inliers,
                             size_t num_correspondences, SolverDiagnostics diagnostics) {
  PoseSolverResult result;
  result.success = true;
  result.cur_from_prev = cur_from_prev;
  result.inliers.assign(num_correspondences, false);
  for (int i : inliers) result.inliers[i] = true;
  diagnostics.inliers = static_cast<int>(inliers.size());
  result.diagnostics = diagnostics;
  return result;
}

}  // namespace cforb
