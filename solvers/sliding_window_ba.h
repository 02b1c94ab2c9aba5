#pragma once
// Optional refinement behind the frame-to-frame solvers: bundle adjustment over the last K frames with the
// points of the tracks they share. Stereo reprojection residuals (StereoReprojectionAnalyticCost) with Huber, the
// oldest pose fixed for the gauge (stereo fixes the scale), Schur elimination of the points, bounded iterations;
// points warm-started from the previous window's when the caller passes them. Solved by the built-in
// SolveWindowLm (solvers/window_lm.h), or by Ceres on request (use_ceres), which takes the same steps.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "solvers/stereo_rig.h"
#include "solvers/window_lm.h"

namespace cforb {

struct WindowObservation {
  int64_t track_id = -1;
  Eigen::Vector2d left = Eigen::Vector2d::Zero();   // (u, v) in the left image of the frame
  Eigen::Vector2d right = Eigen::Vector2d::Zero();  // (u, v) in the right image
};

struct WindowFrame {
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();  // left camera; the initial estimate
  std::vector<WindowObservation> observations;
};

struct SlidingWindowOptions {
  int window_size = 5;            // K: how many frames the caller keeps; Refine() uses the frames it is given
  double huber_delta_px = 1.0;    // on the 4-vector of an observation, as in CeresRansac
  // Bounds the cost per frame. 3, not 10: the window starts from the refined poses of the previous frame and
  // the frame-to-frame estimate, so the first steps do nearly all the work -- on every shared KITTI clip t_err
  // moved by at most 0.04 points and r_err by at most 0.001 deg/m against 10 iterations, the synthetic street
  // not at all, and the window's CPU time fell by about three quarters (docs/results.md, "Speed, issue 15").
  int max_iterations = 3;
  int min_track_frames = 2;       // a point needs at least this many frames to tie poses together
  // Ceres' trust-region solver (DENSE_SCHUR) instead of the built-in one (SolveWindowLm, which takes the same
  // steps to rounding at a fraction of the instructions: docs/results.md, "Speed, third round"). use_sparse_schur
  // and use_iterative_schur imply it.
  bool use_ceres = false;
  bool use_sparse_schur = false;  // Ceres' SPARSE_SCHUR (for large windows) instead of DENSE_SCHUR
  // ITERATIVE_SCHUR (conjugate gradients on the reduced camera system, SCHUR_JACOBI preconditioner) instead of a
  // factorisation; wins over use_sparse_schur when both are set. Measured against DENSE_SCHUR in solvers_bench.
  bool use_iterative_schur = false;
  // A point is triangulated from its first observation with at least this disparity: below 1 px (~386 m on
  // KITTI) the depth is mostly noise and would start far from its optimum.
  double min_disparity_px = 1.0;
  // Ceres' relative cost-change stop. 1e-4 instead of Ceres' 1e-6: on the benchmark's K = 5 window it stops
  // after 5 instead of 7 iterations at a final cost 3e-5 (relative) higher: the per-frame budget matters more.
  double function_tolerance = 1e-4;
  // For the caller (StereoOdometry): pass the previous Refine()'s point_in_world as the next call's initial points,
  // so that only the newest pose and the new tracks start away from their optimum...
  bool warm_start = true;
  // ...and then one iteration suffices: used instead of max_iterations when at least half of the window's points
  // start from `initial_points`. With it the window's instructions per call halve and on every shared KITTI clip
  // t_err moved by at most 0.04 points against the cold 3-iteration window, r_err by at most 0.0011 deg/m, the
  // synthetic street improved (0.127 -> 0.109 %, docs/results.md, "Speed, issue 15: the window").
  int warm_max_iterations = 1;

  void Check() const;  // throws std::invalid_argument
};

struct SlidingWindowResult {
  bool success = false;
  std::string failure_reason;                                   // empty on success
  std::vector<Eigen::Isometry3d> world_from_cam;                // refined, oldest first; the input poses on failure
  std::unordered_map<int64_t, Eigen::Vector3d> point_in_world;  // by track id
  int num_points = 0;
  int num_warm_points = 0;  // of num_points, how many started from `initial_points` instead of a triangulation
  int num_residuals = 0;
  double initial_cost = 0.0;  // Ceres' 0.5 * sum of Huber-robustified squared residuals
  double final_cost = 0.0;
  double ms = 0.0;
};

class SlidingWindowBA {
 public:
  explicit SlidingWindowBA(const SlidingWindowOptions& options = SlidingWindowOptions());
  // `frames` oldest first; their poses are the initial estimates and the first one stays fixed. A track found in
  // `initial_points` (world frame, by track id, e.g. the previous call's point_in_world) starts there; the others
  // are triangulated from their first observation with enough disparity.
  SlidingWindowResult Refine(const StereoRig& rig, const std::vector<WindowFrame>& frames,
                             const std::unordered_map<int64_t, Eigen::Vector3d>* initial_points = nullptr) const;

  const SlidingWindowOptions& options() const { return options_; }

 private:
  // The window as one least-squares problem: poses, the points of the tracks seen >= min_track_frames times
  // (warm from `initial_points` or triangulated), their residuals; counts into `result`.
  void BuildProblem(const StereoRig& rig, const std::vector<WindowFrame>& frames,
                    const std::unordered_map<int64_t, Eigen::Vector3d>* initial_points, WindowLmProblem* problem,
                    std::vector<int64_t>* point_track_ids, SlidingWindowResult* result) const;
  // Refine `problem` in place; false with `failure` set when the solution is not usable.
  bool SolveBuiltIn(const StereoRig& rig, int max_iterations, WindowLmProblem* problem, SlidingWindowResult* result,
                    std::string* failure) const;
  bool SolveWithCeres(const StereoRig& rig, int max_iterations, WindowLmProblem* problem,
                      SlidingWindowResult* result, std::string* failure) const;

  SlidingWindowOptions options_;
};

}  // namespace cforb
