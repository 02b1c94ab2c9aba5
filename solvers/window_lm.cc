#include "solvers/window_lm.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "solvers/stereo_geometry.h"

namespace cforb {
namespace {

using Matrix36 = Eigen::Matrix<double, 3, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("WindowLmOptions: " + what);
}

struct Pose {
  Eigen::Matrix3d rotation;  // of the (possibly not exactly unit) quaternion, the formula Eigen's q * p evaluates
  Eigen::Vector3d translation;
};

bool IsPointFree(const WindowLmProblem& problem, size_t i) {
  return problem.point_constant.empty() || !problem.point_constant[i];
}

std::vector<Pose> PosesOf(const std::vector<std::array<double, 7>>& parameters) {
  std::vector<Pose> poses(parameters.size());
  for (size_t k = 0; k < parameters.size(); ++k) {
    const double* q = parameters[k].data();
    poses[k].rotation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).toRotationMatrix();
    poses[k].translation = Eigen::Vector3d(q[4], q[5], q[6]);
  }
  return poses;
}

// Ceres' HuberLoss: rho(s) = s for s <= d^2, 2 d sqrt(s) - d^2 beyond; rho'(s) = 1 or d / sqrt(s). Its second
// derivative is <= 0 everywhere, so Ceres' Corrector reduces to scaling residual and Jacobian by sqrt(rho'):
// the normal equations get the weight rho'.
void Huber(double s, double delta, double* rho, double* rho_prime) {
  if (s > delta * delta) {
    const double r = std::sqrt(s);
    *rho = 2.0 * delta * r - delta * delta;
    *rho_prime = std::max(std::numeric_limits<double>::min(), delta / r);
  } else {
    *rho = s;
    *rho_prime = 1.0;
  }
}

// The residual of StereoReprojectionAnalyticCost: (u_l, v_l, u_r, v_r), predicted minus observed, of the point
// in the camera `x`. False behind the camera, where that cost fails too.
bool Residual(const StereoRig& rig, const Eigen::Vector3d& x, const WindowLmProblem::Residual& obs,
              Eigen::Vector4d* e) {
  if (!(x.z() > 0.0)) return false;
  const double fz = rig.f / x.z();
  (*e)[0] = fz * x.x() + rig.cu - obs.left.x();
  (*e)[1] = fz * x.y() + rig.cv - obs.left.y();
  (*e)[2] = fz * (x.x() - rig.baseline) + rig.cu - obs.right.x();
  (*e)[3] = fz * x.y() + rig.cv - obs.right.y();
  return true;
}

// 0.5 * sum of rho(|e|^2), Ceres' cost; false when a point is behind a camera.
bool Cost(const StereoRig& rig, double huber_delta, const std::vector<Pose>& poses,
          const std::vector<Eigen::Vector3d>& points, const WindowLmProblem& problem, double* cost) {
  double sum = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    for (int r = problem.point_begin[i]; r < problem.point_begin[i + 1]; ++r) {
      const WindowLmProblem::Residual& obs = problem.residuals[r];
      const Pose& pose = poses[obs.pose];
      Eigen::Vector4d e;
      if (!Residual(rig, pose.rotation * points[i] + pose.translation, obs, &e)) return false;
      double rho, rho_prime;
      Huber(e.squaredNorm(), huber_delta, &rho, &rho_prime);
      sum += 0.5 * rho;
    }
  }
  *cost = sum;
  return true;
}

// The Gauss-Newton normal equations H = J'J, g = J'f of the robustified residuals, in the blocks the Schur
// complement needs: per point V = J_p'J_p and g_p, per pose U = J_c'J_c and g_c, per residual W = J_c'J_p (only
// for free poses). U is block diagonal because a residual touches one pose. A constant point has no V, g_p or W.
struct NormalEquations {
  std::vector<Eigen::Matrix3d> v;
  std::vector<Eigen::Vector3d> g_point;
  std::vector<Matrix6> u;
  std::vector<Vector6> g_pose;
  std::vector<Matrix63> w;
};

bool Linearise(const StereoRig& rig, double huber_delta, const std::vector<Pose>& poses,
               const std::vector<Eigen::Vector3d>& points, const WindowLmProblem& problem, double* cost,
               NormalEquations* normal) {
  normal->v.resize(points.size());
  normal->g_point.resize(points.size());
  normal->u.assign(poses.size(), Matrix6::Zero());
  normal->g_pose.assign(poses.size(), Vector6::Zero());
  normal->w.resize(problem.residuals.size());
  // The rows v_l and v_r of a residual have the same Jacobian, so J'J and J'f are sums over the three distinct rows
  // (u_l, v, u_r) with the weights (1, 2, 1) and the residual combination (e0, e1 + e3, e2).
  const Eigen::Vector3d row_weight(1.0, 2.0, 1.0);
  double sum = 0.0;
  for (size_t i = 0; i < points.size(); ++i) {
    const bool point_free = IsPointFree(problem, i);
    Eigen::Matrix3d v = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g_point = Eigen::Vector3d::Zero();
    for (int r = problem.point_begin[i]; r < problem.point_begin[i + 1]; ++r) {
      const WindowLmProblem::Residual& obs = problem.residuals[r];
      const Pose& pose = poses[obs.pose];
      const Eigen::Vector3d rotated = pose.rotation * points[i];
      const Eigen::Vector3d x = rotated + pose.translation;
      Eigen::Vector4d e;
      if (!Residual(rig, x, obs, &e)) return false;
      double rho, weight;
      Huber(e.squaredNorm(), huber_delta, &rho, &weight);
      sum += 0.5 * rho;
      const Eigen::Matrix3d d_proj = StereoProjectionRows(rig, x);  // as StereoReprojectionAnalyticCost
      const Eigen::Vector3d f(e[0], e[1] + e[3], e[2]);
      Eigen::Matrix3d wj_point;
      if (point_free) {
        const Eigen::Matrix3d j_point = d_proj * pose.rotation;
        wj_point = (weight * row_weight).asDiagonal() * j_point;
        v.noalias() += j_point.transpose() * wj_point;
        g_point.noalias() += weight * (j_point.transpose() * f);
      }
      if (problem.pose_constant[obs.pose]) continue;
      // Ceres' EigenQuaternionManifold: q <- [cos|d|, sin|d| d/|d|] * q, a rotation by 2|d|, so at d = 0
      // x <- x + 2 d x (R p): d x / d d = -2 [R p]x; the translation adds.
      Matrix36 j_pose;
      j_pose.leftCols<3>() = -2.0 * d_proj * Skew(rotated);
      j_pose.rightCols<3>() = d_proj;
      if (point_free) normal->w[r].noalias() = j_pose.transpose() * wj_point;
      normal->u[obs.pose].noalias() += j_pose.transpose() * (weight * row_weight).asDiagonal() * j_pose;
      normal->g_pose[obs.pose].noalias() += weight * (j_pose.transpose() * f);
    }
    normal->v[i] = v;
    normal->g_point[i] = g_point;
  }
  *cost = sum;
  return true;
}

// One LM step: solves (H + diag(H) / radius) delta = -g, diag(H) clamped as Ceres' LevenbergMarquardtStrategy
// does, points eliminated first (Schur complement on the free poses, dense Cholesky as Ceres' DENSE_SCHUR).
struct Step {
  std::vector<Vector6> pose;  // zero for constant poses
  std::vector<Eigen::Vector3d> point;
  double model_cost_change = 0.0;  // -(g'delta + delta'H delta / 2), the decrease the linear model predicts
};

// The inverse of a symmetric 3x3 matrix by its cofactors; false unless it is positive definite (Sylvester: the
// leading minors positive). Closed form because Eigen's LLT::solve(Identity) takes the general triangular-solve
// path with packing even for 3x3: that was a tenth of the window's instructions.
bool InvertPositiveDefinite(const Eigen::Matrix3d& m, Eigen::Matrix3d* inverse) {
  const double c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(1, 2);
  const double c01 = m(0, 2) * m(1, 2) - m(0, 1) * m(2, 2);
  const double c02 = m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1);
  const double det = m(0, 0) * c00 + m(0, 1) * c01 + m(0, 2) * c02;
  if (!(m(0, 0) > 0.0 && m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1) > 0.0 && det > 0.0)) return false;
  const double c11 = m(0, 0) * m(2, 2) - m(0, 2) * m(0, 2);
  const double c12 = m(0, 1) * m(0, 2) - m(0, 0) * m(1, 2);
  const double c22 = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1);
  const double inv_det = 1.0 / det;
  *inverse << c00, c01, c02, c01, c11, c12, c02, c12, c22;
  *inverse *= inv_det;
  return true;
}

bool ComputeStep(const WindowLmOptions& options, const WindowLmProblem& problem, const NormalEquations& normal,
                 double radius, Step* step) {
  const int num_poses = static_cast<int>(problem.cam_from_world.size());
  std::vector<int> block(num_poses, -1);  // a free pose's block in the reduced camera system
  int num_free = 0;
  for (int k = 0; k < num_poses; ++k) {
    if (!problem.pose_constant[k]) block[k] = num_free++;
  }
  auto damped = [&](auto matrix) {
    for (int c = 0; c < matrix.rows(); ++c) {
      matrix(c, c) += std::min(std::max(matrix(c, c), options.min_lm_diagonal), options.max_lm_diagonal) / radius;
    }
    return matrix;
  };

  Eigen::MatrixXd reduced = Eigen::MatrixXd::Zero(6 * num_free, 6 * num_free);  // upper triangle used
  Eigen::VectorXd rhs(6 * num_free);
  for (int k = 0; k < num_poses; ++k) {
    if (block[k] < 0) continue;
    reduced.block<6, 6>(6 * block[k], 6 * block[k]) = damped(normal.u[k]);
    rhs.segment<6>(6 * block[k]) = -normal.g_pose[k];
  }
  const size_t num_points = problem.points.size();
  std::vector<Eigen::Matrix3d> v_inverse(num_points);
  std::vector<Matrix63> t(8);  // W V^-1 of the current point's residuals
  for (size_t i = 0; i < num_points; ++i) {
    if (!IsPointFree(problem, i)) continue;  // nothing to eliminate: its residuals are in U and g_c already
    if (!InvertPositiveDefinite(damped(normal.v[i]), &v_inverse[i])) return false;
    const int begin = problem.point_begin[i];
    const int end = problem.point_begin[i + 1];
    if (static_cast<int>(t.size()) < end - begin) t.resize(end - begin);
    for (int r = begin; r < end; ++r) {
      const int kr = block[problem.residuals[r].pose];
      if (kr < 0) continue;
      t[r - begin].noalias() = normal.w[r] * v_inverse[i];
      rhs.segment<6>(6 * kr).noalias() += t[r - begin] * normal.g_point[i];
      for (int s = begin; s < end; ++s) {
        const int ks = block[problem.residuals[s].pose];
        if (ks < kr) continue;  // the upper triangle: block (kr, ks) with kr <= ks
        reduced.block<6, 6>(6 * kr, 6 * ks).noalias() -= t[r - begin] * normal.w[s].transpose();
      }
    }
  }
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Upper> llt(reduced);
  if (num_free > 0 && llt.info() != Eigen::Success) return false;
  const Eigen::VectorXd pose_step = num_free > 0 ? Eigen::VectorXd(llt.solve(rhs)) : Eigen::VectorXd();
  if (!pose_step.allFinite()) return false;

  step->pose.assign(num_poses, Vector6::Zero());
  for (int k = 0; k < num_poses; ++k) {
    if (block[k] >= 0) step->pose[k] = pose_step.segment<6>(6 * block[k]);
  }
  step->point.resize(num_points);
  // g'delta and delta'H delta with the undamped H: the poses' diagonal blocks, the points' and twice the couplings.
  double g_delta = 0.0;
  double h_delta = 0.0;
  for (int k = 0; k < num_poses; ++k) {
    if (block[k] < 0) continue;
    g_delta += normal.g_pose[k].dot(step->pose[k]);
    h_delta += step->pose[k].dot(normal.u[k] * step->pose[k]);
  }
  for (size_t i = 0; i < num_points; ++i) {
    if (!IsPointFree(problem, i)) {
      step->point[i].setZero();
      continue;
    }
    Eigen::Vector3d b = -normal.g_point[i];
    Eigen::Vector3d coupling = Eigen::Vector3d::Zero();  // W' delta_pose
    for (int r = problem.point_begin[i]; r < problem.point_begin[i + 1]; ++r) {
      const int k = problem.residuals[r].pose;
      if (block[k] >= 0) coupling.noalias() += normal.w[r].transpose() * step->pose[k];
    }
    b -= coupling;
    const Eigen::Vector3d dp = v_inverse[i] * b;
    if (!dp.allFinite()) return false;
    step->point[i] = dp;
    g_delta += normal.g_point[i].dot(dp);
    h_delta += dp.dot(normal.v[i] * dp) + 2.0 * coupling.dot(dp);
  }
  step->model_cost_change = -(g_delta + 0.5 * h_delta);
  return true;
}

// Ceres' EigenQuaternionManifold::Plus for the rotation, plain addition for translation and points.
void Plus(const WindowLmProblem& problem, const Step& step, std::vector<std::array<double, 7>>* cam_from_world,
          std::vector<Eigen::Vector3d>* points) {
  *cam_from_world = problem.cam_from_world;
  for (size_t k = 0; k < cam_from_world->size(); ++k) {
    if (problem.pose_constant[k]) continue;
    double* x = (*cam_from_world)[k].data();
    const Vector6& d = step.pose[k];
    const double norm_delta = std::hypot(d[0], d[1], d[2]);
    if (norm_delta > 0.0) {
      const double sin_by_norm = std::sin(norm_delta) / norm_delta;
      const Eigen::Quaterniond delta_q(std::cos(norm_delta), sin_by_norm * d[0], sin_by_norm * d[1],
                                       sin_by_norm * d[2]);
      const Eigen::Quaterniond q = delta_q * Eigen::Quaterniond(x[3], x[0], x[1], x[2]);
      x[0] = q.x();
      x[1] = q.y();
      x[2] = q.z();
      x[3] = q.w();
    }
    for (int j = 0; j < 3; ++j) x[4 + j] += d[3 + j];
  }
  points->resize(problem.points.size());
  for (size_t i = 0; i < problem.points.size(); ++i) (*points)[i] = problem.points[i] + step.point[i];
}

// Norm of the free parameters (ambient: 7 per free pose, 3 per free point), as Ceres' x_.norm() over its reduced
// program, which has no constant blocks.
double SquaredNormOfFree(const WindowLmProblem& problem, const std::vector<std::array<double, 7>>& cam_from_world,
                         const std::vector<Eigen::Vector3d>& points, const std::vector<std::array<double, 7>>* minus,
                         const std::vector<Eigen::Vector3d>* minus_points) {
  double sum = 0.0;
  for (size_t k = 0; k < cam_from_world.size(); ++k) {
    if (problem.pose_constant[k]) continue;
    for (int j = 0; j < 7; ++j) {
      const double d = cam_from_world[k][j] - (minus ? (*minus)[k][j] : 0.0);
      sum += d * d;
    }
  }
  for (size_t i = 0; i < points.size(); ++i) {
    if (!IsPointFree(problem, i)) continue;
    sum += (minus_points ? (points[i] - (*minus_points)[i]) : points[i]).squaredNorm();
  }
  return sum;
}

}  // namespace

void WindowLmOptions::Check() const {
  Require(huber_delta_px > 0.0, "huber_delta_px must be > 0");
  Require(max_iterations >= 1, "max_iterations must be >= 1");
  Require(function_tolerance >= 0.0, "function_tolerance must be >= 0");
  Require(parameter_tolerance >= 0.0, "parameter_tolerance must be >= 0");
  Require(initial_trust_region_radius > 0.0 && max_trust_region_radius >= initial_trust_region_radius,
          "trust region radii must satisfy 0 < initial <= max");
  Require(min_relative_decrease >= 0.0 && min_relative_decrease < 1.0, "min_relative_decrease must be in [0, 1)");
  Require(min_lm_diagonal > 0.0 && max_lm_diagonal >= min_lm_diagonal, "lm diagonal bounds must satisfy 0 < min <= max");
  Require(max_num_consecutive_invalid_steps >= 1, "max_num_consecutive_invalid_steps must be >= 1");
}

WindowLmSummary SolveWindowLm(const StereoRig& rig, const WindowLmOptions& options, WindowLmProblem* problem) {
  options.Check();
  WindowLmSummary summary;
  if (problem->point_begin.size() != problem->points.size() + 1 ||
      problem->pose_constant.size() != problem->cam_from_world.size() ||
      (!problem->point_constant.empty() && problem->point_constant.size() != problem->points.size()) ||
      problem->point_begin.back() != static_cast<int>(problem->residuals.size())) {
    summary.message = "inconsistent problem";
    return summary;
  }
  NormalEquations normal;
  double cost = 0.0;
  if (!Linearise(rig, options.huber_delta_px, PosesOf(problem->cam_from_world), problem->points, *problem, &cost,
                 &normal)) {
    summary.message = "the initial point has a point behind a camera";
    return summary;
  }
  summary.usable = true;
  summary.initial_cost = summary.final_cost = cost;
  double radius = options.initial_trust_region_radius;
  double decrease_factor = 2.0;
  double x_norm = -1.0;  // Ceres' TrustRegionMinimizer sets it only after the first accepted step
  int consecutive_invalid = 0;
  Step step;
  std::vector<std::array<double, 7>> candidate_poses;
  std::vector<Eigen::Vector3d> candidate_points;
  auto reject = [&]() {
    ++summary.num_unsuccessful_steps;
    radius = std::max(radius / decrease_factor, 1e-32);
    decrease_factor *= 2.0;
  };
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    summary.num_iterations = iteration;
    if (!ComputeStep(options, *problem, normal, radius, &step) || !(step.model_cost_change > 0.0)) {
      if (++consecutive_invalid >= options.max_num_consecutive_invalid_steps) {
        summary.message = "too many consecutive invalid steps";
        summary.usable = false;  // Ceres ends with FAILURE, whose solution it declares unusable
        return summary;
      }
      reject();
      continue;
    }
    consecutive_invalid = 0;
    Plus(*problem, step, &candidate_poses, &candidate_points);
    double candidate_cost = std::numeric_limits<double>::max();
    if (!Cost(rig, options.huber_delta_px, PosesOf(candidate_poses), candidate_points, *problem, &candidate_cost)) {
      candidate_cost = std::numeric_limits<double>::max();
    }
    // Ceres' convergence tests end the solve without taking the step.
    const double step_norm =
        std::sqrt(SquaredNormOfFree(*problem, candidate_poses, candidate_points, &problem->cam_from_world,
                                    &problem->points));
    if (step_norm <= options.parameter_tolerance * (x_norm + options.parameter_tolerance)) {
      summary.message = "parameter tolerance reached";
      return summary;
    }
    if (std::fabs(cost - candidate_cost) <= options.function_tolerance * cost) {
      summary.message = "function tolerance reached";
      return summary;
    }
    const double relative_decrease = candidate_cost >= std::numeric_limits<double>::max()
                                         ? std::numeric_limits<double>::lowest()
                                         : (cost - candidate_cost) / step.model_cost_change;
    if (!(relative_decrease > options.min_relative_decrease)) {
      reject();
      continue;
    }
    // Accepted.
    problem->cam_from_world.swap(candidate_poses);
    problem->points.swap(candidate_points);
    cost = candidate_cost;
    summary.final_cost = cost;
    ++summary.num_successful_steps;
    x_norm = std::sqrt(SquaredNormOfFree(*problem, problem->cam_from_world, problem->points, nullptr, nullptr));
    radius = std::min(options.max_trust_region_radius,
                      radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * relative_decrease - 1.0, 3)));
    decrease_factor = 2.0;
    if (iteration == options.max_iterations) break;  // no further step: the Jacobian is not needed
    double relinearised_cost = 0.0;
    if (!Linearise(rig, options.huber_delta_px, PosesOf(problem->cam_from_world), problem->points, *problem,
                   &relinearised_cost, &normal)) {
      summary.message = "evaluation failed after an accepted step";
      return summary;
    }
  }
  summary.message = "maximum number of iterations reached";
  return summary;
}

}  // namespace cforb
