#include "solvers/sliding_window_ba.h"

#include <ceres/ceres.h>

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

  std::unordered_map<int64_t, std::vector<ObservationRef>> tracks;
  for (int f = 0; f < static_cast<int>(frames.size()); ++f) {
    for (int i = 0; i < static_cast<int>(frames[f].observations.size()); ++i) {
      tracks[frames[f].observations[i].track_id].push_back({f, i});
    }
  }

  std::vector<std::array<double, 7>> cam_from_world;
  for (const WindowFrame& frame : frames) cam_from_world.push_back(PoseToParameters(frame.world_from_cam.inverse()));
  // The points in one array, reserved so that it never moves, in the (deterministic) order of `tracks`: the Schur
  // ordering below sorts each group by address, so the addresses must follow that order for runs to repeat.
  std::vector<Eigen::Vector3d> points;
  std::vector<int64_t> point_track_ids;
  points.reserve(tracks.size());
  point_track_ids.reserve(tracks.size());
  std::vector<int> residuals_per_frame(frames.size(), 0);

  ceres::HuberLoss huber(options_.huber_delta_px);
  PoseManifold pose_manifold;
  // The costs live here (a deque never moves its elements), not one heap object each owned by the problem; the
  // blocks are built correctly by construction, so Ceres' per-block checks of AddResidualBlock are skipped.
  std::deque<StereoReprojectionAnalyticCost> costs;
  ceres::Problem::Options problem_options = BorrowedLossAndManifold();
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.disable_all_safety_checks = true;
  ceres::Problem problem(problem_options);
  // Points eliminated first, poses in the reduced camera system: given, so Ceres need not search for the order.
  auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (const auto& [track_id, refs] : tracks) {
    if (static_cast<int>(refs.size()) < options_.min_track_frames) continue;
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
    for (const ObservationRef& ref : refs) {
      if (initialised) break;
      const WindowObservation& o = frames[ref.frame].observations[ref.index];
      Eigen::Vector3d point_in_cam;
      if (o.left.x() - o.right.x() >= options_.min_disparity_px &&
          TriangulateStereo(rig, o.left, o.right, &point_in_cam)) {
        point_in_world = frames[ref.frame].world_from_cam * point_in_cam;
        initialised = true;
        break;
      }
    }
    if (!initialised) continue;
    points.push_back(point_in_world);
    double* point = points.back().data();
    int added = 0;
    for (const ObservationRef& ref : refs) {
      const WindowObservation& o = frames[ref.frame].observations[ref.index];
      // The cost refuses points behind the camera; such an observation is a mismatch anyway.
      if (!((frames[ref.frame].world_from_cam.inverse() * point_in_world).z() > 0.0)) continue;
      if (!o.left.allFinite() || !o.right.allFinite()) continue;
      costs.emplace_back(rig, o.left, o.right);
      problem.AddResidualBlock(&costs.back(), &huber, cam_from_world[ref.frame].data(), point);
      ++residuals_per_frame[ref.frame];
      ++added;
    }
    if (added == 0) {
      points.pop_back();  // no residual block refers to it
    } else {
      point_track_ids.push_back(track_id);
      ordering->AddElementToGroup(point, 0);
      result.num_residuals += added;
      result.num_warm_points += warm;
    }
  }
  result.num_points = static_cast<int>(points.size());
  if (result.num_points == 0) {
    return fail("no track is seen in >= " + std::to_string(options_.min_track_frames) +
                " frames with a disparity >= " + std::to_string(options_.min_disparity_px) + " px");
  }
  for (size_t f = 0; f < frames.size(); ++f) {
    if (!problem.HasParameterBlock(cam_from_world[f].data())) continue;
    problem.SetManifold(cam_from_world[f].data(), &pose_manifold);
    ordering->AddElementToGroup(cam_from_world[f].data(), 1);
    // The oldest pose is the gauge; a frame seeing fewer than 3 points has an unconstrained pose: keep it.
    if (f == 0 || residuals_per_frame[f] < 3) problem.SetParameterBlockConstant(cam_from_world[f].data());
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
  solver_options.max_num_iterations =
      2 * result.num_warm_points >= result.num_points ? options_.warm_max_iterations : options_.max_iterations;
  solver_options.function_tolerance = options_.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  if (!summary.IsSolutionUsable()) return fail("Ceres gave no usable solution: " + summary.message);

  std::vector<Eigen::Isometry3d> refined;
  for (const auto& parameters : cam_from_world) refined.push_back(ParametersToPose(parameters.data()).inverse());
  for (const auto& pose : refined) {
    if (!IsFinite(pose)) return fail("the refined window has a non-finite pose");
  }
  result.world_from_cam = std::move(refined);
  result.point_in_world.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].allFinite()) result.point_in_world.emplace(point_track_ids[i], points[i]);
  }
  result.success = true;
  result.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace cforb
