#pragma once
// A dedicated Levenberg-Marquardt solver for the sliding window's bundle adjustment and CeresRansac's refinement:
// stereo reprojection residuals (the 4-vector of StereoReprojectionAnalyticCost) with a Huber loss, 7-parameter
// poses [quaternion x, y, z, w, translation] updated on Ceres' EigenQuaternionManifold x R^3, free 3-d points
// eliminated by the Schur complement, constant ones (CeresRansac's inliers) only data.
//
// Why not Ceres: on the K = 5 window (~1,000 points, ~2,700 residuals, 1 iteration) Ceres' own machinery was
// ~95 % of a Refine() (KITTI 06, callgrind: the cost functions 5.6 %, the rest per-block evaluation overhead, the
// dynamic-size <-1,-1,-1> Schur eliminator -- Ceres 2.1 ships no <4,3,6> one --, problem construction and
// preprocessing). This solver follows Ceres' trust-region loop step for step (LM strategy with Ceres' defaults:
// initial radius 1e4, diag(J'J) clamped to [1e-6, 1e32], radius update 1 / max(1/3, 1 - (2 rho - 1)^3), the
// function and parameter tolerance tests that end the solve without taking the step), so the result equals Ceres'
// DENSE_SCHUR solve to rounding (window_lm_test). Not replicated: the gradient tolerance (1e-10, never reached by
// these problems), the minimum radius (1e-32) and time limits; after the last iteration no Jacobian is evaluated.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "solvers/stereo_rig.h"

namespace cforb {

struct WindowLmProblem {
  struct Residual {
    int pose = 0;  // index into cam_from_world
    Eigen::Vector2d left = Eigen::Vector2d::Zero();
    Eigen::Vector2d right = Eigen::Vector2d::Zero();
  };
  // [quaternion x, y, z, w (Eigen's order), translation], see PoseToParameters(); refined in place.
  std::vector<std::array<double, 7>> cam_from_world;
  std::vector<char> pose_constant;       // per pose: held fixed (the gauge, a pose seeing too few points)
  std::vector<Eigen::Vector3d> points;   // in the world; refined in place
  // Per point, or empty (all free): held fixed. Its residuals still constrain the poses, but it has no step, is
  // not eliminated and is not in the parameter tolerance's norm: a fixed point is data, as in Ceres, where it is
  // no parameter block (CeresRansac's inliers whose points are not refined). A residual with both its point and
  // its pose constant would count in the cost here but in Ceres' fixed_cost, outside its function tolerance test:
  // neither caller builds one.
  std::vector<char> point_constant;
  std::vector<Residual> residuals;       // grouped by point: point i owns [point_begin[i], point_begin[i + 1])
  std::vector<int> point_begin;          // points.size() + 1 entries, the last one residuals.size()
};

struct WindowLmOptions {
  double huber_delta_px = 1.0;
  int max_iterations = 3;
  // Ceres' Solver::Options defaults for the rest, so that this solver takes Ceres' steps.
  double function_tolerance = 1e-6;
  double parameter_tolerance = 1e-8;
  double initial_trust_region_radius = 1e4;
  double max_trust_region_radius = 1e16;
  double min_relative_decrease = 1e-3;
  double min_lm_diagonal = 1e-6;
  double max_lm_diagonal = 1e32;
  int max_num_consecutive_invalid_steps = 5;

  void Check() const;  // throws std::invalid_argument
};

struct WindowLmSummary {
  // False when the initial point cannot be evaluated (a point behind a camera) or after
  // max_num_consecutive_invalid_steps invalid steps in a row (Ceres' FAILURE); the parameters are then unchanged
  // or those of the last accepted step.
  bool usable = false;
  std::string message;
  double initial_cost = 0.0;  // 0.5 * sum of Huber-robustified squared residuals, as Ceres reports it
  double final_cost = 0.0;
  int num_iterations = 0;  // iterations started, including one that a tolerance test ends the solve at
  int num_successful_steps = 0;
  // Rejected and invalid steps, not the one a tolerance test or the invalid-step limit ends the solve at. Ceres'
  // Summary counts the initial evaluation as a successful step too: its num_successful_steps +
  // num_unsuccessful_steps is 1 + num_successful_steps + num_unsuccessful_steps here.
  int num_unsuccessful_steps = 0;
};

// Refines problem->cam_from_world (the free poses) and problem->points (the free points) in place.
WindowLmSummary SolveWindowLm(const StereoRig& rig, const WindowLmOptions& options, WindowLmProblem* problem);

}  // namespace cforb
