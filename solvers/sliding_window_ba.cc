#include "solvers/sliding_window_ba.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <stdexcept>
#include <utility>

#include "solvers/ransac.h"
#include "solvers/stereo_geometry.h"
#include "solvers/stereo_reprojection_cost.h"

namespace cforb {
namespace {

void Require(bool condition, const std::string& what) {
  if (!condition) throw std::invalid_argument("SlidingWindowOptions: " + what);
}

struct ObservationRef {
  int64_t track_id = -1;
  int frame = 0;
  int index = 0;
};

ceres::LinearSolverType PickLinearSolver(bool sparse, ceres::SparseLinearAlgebraLibraryType* library) {
  if (!sparse) return ceres::DENSE_SCHUR;
  for (const auto candidate : {ceres::SUITE_SPARSE, ceres::EIGEN_SPARSE, ceres::ACCELERATE_SPARSE}) {
    if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(candidate)) {
      *library = candidate;
      return ceres::SPARSE_SCHUR;
    }
  }
  return ceres::DENSE_SCHUR;  // this Ceres has no sparse library: the dense Schur complement still works
}

}  // namespace

void SlidingWindowOptions::Check() const {
  Require(window_size >= 2, "window_size must be >= 2");
  Require(huber_delta_px > 0.0, "huber_delta_px must be > 0");
  Require(max_iterations >= 1, "max_iterations must be >= 1");
  Require(warm_max_iterations >= 1, "warm_max_iterations must be >= 1");
  Require(min_track_frames >= 2, "min_track_frames must be >= 2");
  Require(min_disparity_px > 0.0, "min_disparity_px must be > 0");
  Require(function_tolerance > 0.0 && function_tolerance < 1.0, "function_tolerance must be in (0, 1)");
}

SlidingWindowBA::SlidingWindowBA(const SlidingWindowOptions& options) : options_(options) { options_.Check(); }

SlidingWindowResult SlidingWindowBA::Refine(const StereoRig& rig, const std::vector<WindowFrame>& frames,
                                            const std::unordered_map<int64_t, Eigen::Vector3d>* initial_points) const {
  const auto start = std::chrono::steady_clock::now();
  CheckRig(rig);
  SlidingWindowResult result;
  for (const WindowFrame& frame : frames) result.world_from_cam.push_back(frame.world_from_cam);
  auto fail = [&](const std::string& reason) {
    result.success = false;
    result.failure_reason = reason;
    result.point_in_world.clear();
    result.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
  };
  if (frames.size() < 2) return fail("a window needs at least 2 frames, got " + std::to_string(frames.size()));
  for (const WindowFrame& frame : frames) {
    if (!IsFinite(frame.world_from_cam)) return fail("a window pose is not finite");
  }

  WindowLmProblem problem;
  std::vector<int64_t> point_track_ids;
  BuildProblem(rig, frames, initial_points, &problem, &point_track_ids, &result);
  result.num_points = static_cast<int>(problem.points.size());
  if (result.num_points == 0) {
    return fail("no track is seen in >= " + std::to_string(options_.min_track_frames) +
                " frames with a disparity >= " + std::to_string(options_.min_disparity_px) + " px");
  }
  const int max_iterations =
      2 * result.num_warm_points >= result.num_points ? options_.warm_max_iterations : options_.max_iterations;
  const bool use_ceres = options_.use_ceres || options_.use_sparse_schur || options_.use_iterative_schur;
  std::string failure;
  if (!(use_ceres ? SolveWithCeres(rig, max_iterations, &problem, &result, &failure)
                  : SolveBuiltIn(rig, max_iterations, &problem, &result, &failure))) {
    return fail(failure);
  }

  std::vector<Eigen::Isometry3d> refined;
  for (const auto& parameters : problem.cam_from_world) {
    refined.push_back(ParametersToPose(parameters.data()).inverse());
  }
  for (const auto& pose : refined) {
    if (!IsFinite(pose)) return fail("the refined window has a non-finite pose");
  }
  result.world_from_cam = std::move(refined);
  result.point_in_world.reserve(problem.points.size());
  for (size_t i = 0; i < problem.points.size(); ++i) {
    if (problem.points[i].allFinite()) result.point_in_world.emplace(point_track_ids[i], problem.points[i]);
  }
  result.success = true;
  result.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void SlidingWindowBA::BuildProblem(const StereoRig& rig, const std::vector<WindowFrame>& frames,
                                   const std::unordered_map<int64_t, Eigen::Vector3d>* initial_points,
                                   WindowLmProblem* problem, std::vector<int64_t>* point_track_ids,
                                   SlidingWindowResult* result) const {
  // The observations grouped by track, oldest frame first: one sorted array instead of a map of per-track vectors
  // (which cost an allocation per track); the points follow in track-id order, the same in every run.
  std::vector<ObservationRef> refs;
  size_t total = 0;
  for (const WindowFrame& frame : frames) total += frame.observations.size();
  refs.reserve(total);
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    for (int i = 0; i < static_cast<int>(frames[f].observations.size()); ++i) {
      refs.push_back({frames[f].observations[i].track_id, f, i});
    }
  }
  std::sort(refs.begin(), refs.end(), [](const ObservationRef& a, const ObservationRef& b) {
    return a.track_id != b.track_id ? a.track_id < b.track_id : (a.frame != b.frame ? a.frame < b.frame : a.index < b.index);
  });

  std::vector<Eigen::Isometry3d> cam_from_world;
  for (const WindowFrame& frame : frames) {
    cam_from_world.push_back(frame.world_from_cam.inverse());
    problem->cam_from_world.push_back(PoseToParameters(cam_from_world.back()));
  }
  std::vector<int> residuals_per_frame(frames.size(), 0);
  problem->points.reserve(refs.size() / 2 + 1);
  problem->residuals.reserve(refs.size());
  problem->point_begin.reserve(refs.size() / 2 + 2);
  problem->point_begin.push_back(0);
  for (size_t begin = 0; begin < refs.size();) {
    size_t end = begin + 1;
    while (end < refs.size() && refs[end].track_id == refs[begin].track_id) ++end;
    const int64_t track_id = refs[begin].track_id;
    const size_t num_refs = end - begin;
    const size_t first = begin;
    begin = end;
    if (static_cast<int>(num_refs) < options_.min_track_frames) continue;
    Eigen::Vector3d point_in_world;
    bool initialised = false;
    bool warm = false;
    if (initial_points != nullptr) {
      const auto it = initial_points->find(track_id);
      if (it != initial_points->end() && it->second.allFinite()) {
        point_in_world = it->second;
        initialised = warm = true;
      }
    }
    for (size_t r = first; r < end && !initialised; ++r) {
      const WindowObservation& o = frames[refs[r].frame].observations[refs[r].index];
      Eigen::Vector3d point_in_cam;
      if (o.left.x() - o.right.x() >= options_.min_disparity_px &&
          TriangulateStereo(rig, o.left, o.right, &point_in_cam)) {
        point_in_world = frames[refs[r].frame].world_from_cam * point_in_cam;
        initialised = true;
      }
    }
    if (!initialised) continue;
    int added = 0;
    for (size_t r = first; r < end; ++r) {
      const int f = refs[r].frame;
      const WindowObservation& o = frames[f].observations[refs[r].index];
      // The cost refuses points behind the camera; such an observation is a mismatch anyway.
      if (!((cam_from_world[f] * point_in_world).z() > 0.0)) continue;
      if (!o.left.allFinite() || !o.right.allFinite()) continue;
      problem->residuals.push_back({f, o.left, o.right});
      ++residuals_per_frame[f];
      ++added;
    }
    if (added == 0) continue;  // no residual refers to it
    problem->points.push_back(point_in_world);
    problem->point_begin.push_back(static_cast<int>(problem->residuals.size()));
    point_track_ids->push_back(track_id);
    result->num_residuals += added;
    result->num_warm_points += warm;
  }
  // The oldest pose is the gauge; a frame seeing fewer than 3 points has an unconstrained pose: keep it.
  for (size_t f = 0; f < frames.size(); ++f) problem->pose_constant.push_back(f == 0 || residuals_per_frame[f] < 3);
}

bool SlidingWindowBA::SolveBuiltIn(const StereoRig& rig, int max_iterations, WindowLmProblem* problem,
                                   SlidingWindowResult* result, std::string* failure) const {
  WindowLmOptions lm;
  lm.huber_delta_px = options_.huber_delta_px;
  lm.max_iterations = max_iterations;
  lm.function_tolerance = options_.function_tolerance;
  const WindowLmSummary summary = SolveWindowLm(rig, lm, problem);
  result->initial_cost = summary.initial_cost;
  result->final_cost = summary.final_cost;
  if (!summary.usable) *failure = "the window solver gave no usable solution: " + summary.message;
  return summary.usable;
}

bool SlidingWindowBA::SolveWithCeres(const StereoRig& rig, int max_iterations, WindowLmProblem* problem,
                                     SlidingWindowResult* result, std::string* failure) const {
  ceres::HuberLoss huber(options_.huber_delta_px);
  PoseManifold pose_manifold;
  // The costs live here (a deque never moves its elements), not one heap object each owned by the problem; the
  // blocks are built correctly by construction, so Ceres' per-block checks of AddResidualBlock are skipped.
  std::deque<StereoReprojectionAnalyticCost> costs;
  ceres::Problem::Options problem_options = BorrowedLossAndManifold();
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.disable_all_safety_checks = true;
  ceres::Problem ceres_problem(problem_options);
  // Points eliminated first, poses in the reduced camera system: given, so Ceres need not search for the order.
  // The groups sort by address; the points live in one array in track order, so runs repeat.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (size_t i = 0; i < problem->points.size(); ++i) {
    double* point = problem->points[i].data();
    for (int r = problem->point_begin[i]; r < problem->point_begin[i + 1]; ++r) {
      const WindowLmProblem::Residual& obs = problem->residuals[r];
      costs.emplace_back(rig, obs.left, obs.right);
      ceres_problem.AddResidualBlock(&costs.back(), &huber, problem->cam_from_world[obs.pose].data(), point);
    }
    ordering->AddElementToGroup(point, 0);
  }
  for (size_t f = 0; f < problem->cam_from_world.size(); ++f) {
    double* pose = problem->cam_from_world[f].data();
    if (!ceres_problem.HasParameterBlock(pose)) continue;
    ceres_problem.SetManifold(pose, &pose_manifold);
    ordering->AddElementToGroup(pose, 1);
    if (problem->pose_constant[f]) ceres_problem.SetParameterBlockConstant(pose);
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type =
      PickLinearSolver(options_.use_sparse_schur, &solver_options.sparse_linear_algebra_library_type);
  if (options_.use_iterative_schur) {
    solver_options.linear_solver_type = ceres::ITERATIVE_SCHUR;
    solver_options.preconditioner_type = ceres::SCHUR_JACOBI;
  }
  solver_options.linear_solver_ordering = ordering;
  solver_options.num_threads = 1;
  // Levenberg-Marquardt's diag(J'J) damping makes the steps invariant to column scaling, so Ceres' Jacobi scaling
  // only costs (two passes over the Jacobian per evaluation): KITTI 06 poses without it differ by 5e-14 m.
  solver_options.jacobi_scaling = false;
  solver_options.max_num_iterations = max_iterations;
  solver_options.function_tolerance = options_.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &ceres_problem, &summary);
  result->initial_cost = summary.initial_cost;
  result->final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable()) *failure = "Ceres gave no usable solution: " + summary.message;
  return summary.IsSolutionUsable();
}

}  // namespace cforb
