#include "solvers/disparity_offset.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solvers/stereo_geometry.h"

namespace cforb {
namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("DisparityOffsetOptions: " + what);
}

using Matrix7d = Eigen::Matrix<double, 7, 7>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

// One correspondence's point as triangulated with the offset added to its previous disparity (nullopt when that
// disparity is not positive), and d point / d offset.
bool PointWithOffset(const StereoRig& rig, const StereoCorrespondence& c, double offset, Eigen::Vector3d* point,
                     Eigen::Vector3d* d_point_d_offset) {
  const double disparity = c.left_in_prev.x() - c.right_in_prev.x() + offset;
  if (!(disparity > 0.0)) return false;
  const double z = rig.f * rig.baseline / disparity;
  *point = Eigen::Vector3d((c.left_in_prev.x() - rig.cu) * z / rig.f, (c.left_in_prev.y() - rig.cv) * z / rig.f, z);
  *d_point_d_offset = -*point / disparity;  // z = f b / d: dz/dd = -z / d, and x, y scale with z
  return true;
}

// The Huber-weighted normal equations of the 7-parameter problem (pose increment [omega, v] of
// StereoResidual, then the offset) at (cur_from_prev, offset). Each correspondence is one block of 4 residuals
// (u_l, v_l, u_r, v_r) under one Huber weight (iteratively reweighted least squares); returns the robust cost.
double NormalEquations(const StereoRig& rig, const Correspondences& correspondences, const std::vector<bool>& use,
                       const Eigen::Isometry3d& cur_from_prev, double offset, double huber_delta, Matrix7d* h,
                       Vector7d* g, int* used) {
  h->setZero();
  g->setZero();
  *used = 0;
  double cost = 0.0;
  Eigen::Matrix<double, 4, 7> jacobian;
  for (size_t i = 0; i < correspondences.size(); ++i) {
    if (!use[i]) continue;
    StereoCorrespondence c = correspondences[i];
    Eigen::Vector3d d_point_d_offset;
    if (!PointWithOffset(rig, c, offset, &c.point_in_prev, &d_point_d_offset)) continue;
    Vector4d r;
    Matrix46d d_r_d_pose;
    if (!StereoResidual(rig, cur_from_prev, c, &r, &d_r_d_pose)) continue;
    // The measured right u is the true one shifted right by the offset (disparity = true - offset).
    r[2] += offset;
    jacobian.leftCols<6>() = d_r_d_pose;
    // d r / d point_in_cur is the translation part of the pose Jacobian.
    jacobian.col(6) = d_r_d_pose.rightCols<3>() * (cur_from_prev.linear() * d_point_d_offset);
    jacobian(2, 6) += 1.0;
    const double squared = r.squaredNorm();
    const double limit = huber_delta * huber_delta;
    const double weight = squared <= limit ? 1.0 : huber_delta / std::sqrt(squared);
    cost += squared <= limit ? squared : 2.0 * huber_delta * std::sqrt(squared) - limit;
    h->noalias() += weight * jacobian.transpose() * jacobian;
    g->noalias() += weight * jacobian.transpose() * r;
    ++*used;
  }
  return cost;
}

}  // namespace

void DisparityOffsetOptions::Check() const {
  Require(std::isfinite(initial_px) && std::abs(initial_px) <= max_abs_px, "initial_px must be finite, |.| <= max_abs_px");
  Require(prior_sigma_px > 0.0, "prior_sigma_px must be > 0");
  Require(max_abs_px > 0.0, "max_abs_px must be > 0");
  Require(std::isfinite(significance_sigmas) && significance_sigmas >= 0.0, "significance_sigmas must be >= 0");
  Require(min_inliers >= 7, "min_inliers must be >= 7 (seven parameters)");
  Require(huber_delta_px > 0.0, "huber_delta_px must be > 0");
  Require(max_iterations >= 1, "max_iterations must be >= 1");
}

// Written out rather than handed to Ceres: 7 parameters of a few hundred points, where a ceres::Problem with
// autodiff built every frame took 3x as long (bench/solvers_bench BM_DisparityOffset, docs/results.md).
DisparityOffsetEstimate EstimateDisparityOffset(const StereoRig& rig, const Correspondences& correspondences,
                                                const std::vector<bool>& inliers,
                                                const Eigen::Isometry3d& cur_from_prev,
                                                const DisparityOffsetOptions& options) {
  DisparityOffsetEstimate estimate;
  std::vector<bool> use(correspondences.size());
  for (size_t i = 0; i < correspondences.size(); ++i) {
    const StereoCorrespondence& c = correspondences[i];
    use[i] = (inliers.empty() || (i < inliers.size() && inliers[i])) && c.left_in_prev.allFinite() &&
             c.left_in_prev.x() - c.right_in_prev.x() > 0.0;
  }
  Eigen::Isometry3d pose = cur_from_prev;
  double offset = 0.0;
  Matrix7d h;
  Vector7d g;
  int used = 0;
  double cost = NormalEquations(rig, correspondences, use, pose, offset, options.huber_delta_px, &h, &g, &used);
  if (used < options.min_inliers) return estimate;
  // Levenberg-Marquardt (damping as Ceres's: lambda * diag(H), the diagonal floored at 1e-6), because the offset
  // has no information at all while the pose is still far from the motion (no parallax at the identity).
  double lambda = 1e-4;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    Matrix7d damped = h;
    damped.diagonal() += lambda * h.diagonal().cwiseMax(1e-6);
    const Vector7d step = -damped.ldlt().solve(g);
    if (!step.allFinite()) break;
    const Eigen::Isometry3d trial_pose = ApplyIncrement(step.head<6>(), pose);
    const double trial_offset = offset + step[6];
    Matrix7d trial_h;
    Vector7d trial_g;
    int trial_used = 0;
    const double trial_cost = NormalEquations(rig, correspondences, use, trial_pose, trial_offset,
                                              options.huber_delta_px, &trial_h, &trial_g, &trial_used);
    // A trial that loses a point (behind a camera, or its disparity no longer positive) is not comparable by
    // cost: it is refused like a cost increase, so every accepted step sums over the same points.
    if (trial_used != used || !(trial_cost <= cost)) {
      lambda *= 10.0;
      continue;
    }
    const double decrease = cost - trial_cost;
    pose = trial_pose, offset = trial_offset, cost = trial_cost, h = trial_h, g = trial_g;
    lambda = std::max(lambda / 3.0, 1e-12);
    // Converged as Ceres's defaults judge it: relative cost decrease below 1e-6, or a step below 1e-8.
    if (decrease <= 1e-6 * cost || step.norm() <= 1e-8) break;
  }
  if (!std::isfinite(offset) || std::abs(offset) > options.max_abs_px) return estimate;

  // The offset's variance from the Gauss-Newton information J^T J (Huber-weighted) at the solution, with the
  // residuals' unit (pixel) noise. Rank deficient (no motion, no parallax): not observable in this frame.
  const Eigen::FullPivLU<Matrix7d> lu(h);
  if (!lu.isInvertible()) return estimate;
  const double variance = lu.inverse()(6, 6);
  if (!(variance > 0.0) || !std::isfinite(variance)) return estimate;
  estimate.valid = true;
  estimate.offset_px = offset;
  estimate.sigma_px = std::sqrt(variance);
  return estimate;
}

Correspondences WithDisparityOffset(const StereoRig& rig, const Correspondences& correspondences, double offset_px) {
  if (offset_px == 0.0) return correspondences;
  Correspondences corrected;
  corrected.reserve(correspondences.size());
  for (StereoCorrespondence c : correspondences) {
    c.right_in_prev.x() -= offset_px;
    c.right_in_cur.x() -= offset_px;
    Eigen::Vector3d point;
    // A disparity that the offset makes non-positive keeps its old point: the solvers treat it as at infinity
    // or an outlier either way.
    if (TriangulateStereo(rig, c.left_in_prev, c.right_in_prev, &point)) c.point_in_prev = point;
    corrected.push_back(c);
  }
  return corrected;
}

DisparityOffsetFilter::DisparityOffsetFilter(const DisparityOffsetOptions& options) : options_(options) {
  options_.Check();
  Reset();
}

void DisparityOffsetFilter::Reset() {
  information_ = 1.0 / (options_.prior_sigma_px * options_.prior_sigma_px);
  weighted_sum_ = information_ * options_.initial_px;
  frames_ = 0;
}

void DisparityOffsetFilter::Update(double applied_px, const DisparityOffsetEstimate& residual) {
  if (!options_.estimate || !residual.valid) return;
  const double total = applied_px + residual.offset_px;
  if (!std::isfinite(total) || std::abs(total) > options_.max_abs_px) return;
  const double information = 1.0 / (residual.sigma_px * residual.sigma_px);
  information_ += information;
  weighted_sum_ += information * total;
  ++frames_;
}

double DisparityOffsetFilter::Pooled() const {
  return options_.estimate ? weighted_sum_ / information_ : options_.initial_px;
}

double DisparityOffsetFilter::Value() const {
  const double pooled = Pooled();
  return std::abs(pooled - options_.initial_px) > options_.significance_sigmas * Sigma() ? pooled : options_.initial_px;
}

double DisparityOffsetFilter::Sigma() const {
  return options_.estimate ? 1.0 / std::sqrt(information_) : 0.0;
}

}  // namespace cforb
