#pragma once
// The RANSAC loop both frame-to-frame solvers share: screening of the input (too few / behind / at infinity /
// collinear), seeded 3-point sampling, scoring by the paper's Definition 1 and the adaptive early exit.
// The minimal solver (how a hypothesis is made from 3 points) is what differs between the solvers.
#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "solvers/correspondence.h"
#include "solvers/pose_solver.h"
#include "solvers/stereo_rig.h"

namespace cforb {

struct RansacSettings {
  int max_iterations = 200;            // minimal samples drawn at most
  double confidence = 0.999;           // early exit once this sure of an outlier-free sample; >= 1 disables it
  double inlier_threshold_px2 = 16.0;  // theta of Definition 1: left + right squared reprojection error
  int min_inliers = 6;
  double min_depth_m = 0.1;     // closer points (or behind) cannot be used
  double max_depth_m = 1000.0;  // farther points count as at infinity: they fix no translation
  uint64_t seed = 0;
};

using MinimalSample = std::array<int, 3>;
// Makes cur_from_prev from 3 correspondences (indices into the input); false when it cannot.
using MinimalSolver = std::function<bool(const MinimalSample& sample, Eigen::Isometry3d* cur_from_prev)>;

struct RansacOutcome {
  SolverFailure failure = SolverFailure::kNone;
  std::string reason;
  std::vector<int> usable;  // indices of finite correspondences in front of the camera and not at infinity
  Eigen::Isometry3d cur_from_prev = Eigen::Isometry3d::Identity();
  std::vector<int> inliers;  // of the best hypothesis, indices into the input
  int hypotheses = 0;
};

RansacOutcome RunRansac(const StereoRig& rig, const Correspondences& correspondences, const RansacSettings& settings,
                        const std::optional<Eigen::Isometry3d>& prior, const MinimalSolver& minimal_solver);

// Indices among `candidates` whose Definition 1 error under `cur_from_prev` is below the threshold.
std::vector<int> FindInliers(const StereoRig& rig, const Correspondences& correspondences,
                             const std::vector<int>& candidates, const Eigen::Isometry3d& cur_from_prev,
                             double inlier_threshold_px2);

// Throws std::invalid_argument("<owner>: <what>") unless `condition` holds: the options structs' Check().
inline void RequireOption(bool condition, const char* owner, const std::string& what) {
  if (!condition) throw std::invalid_argument(std::string(owner) + ": " + what);
}

// Both solvers' options carry the same RANSAC fields under the same names; this checks those.
template <typename SolverOptions>
void CheckRansacFields(const SolverOptions& o, const char* owner) {
  RequireOption(o.ransac_iterations >= 1, owner, "ransac_iterations must be >= 1");
  RequireOption(o.confidence > 0.0 && o.confidence <= 1.0, owner, "confidence must be in (0, 1]");
  RequireOption(o.inlier_threshold_px2 > 0.0, owner, "inlier_threshold_px2 must be > 0");
  RequireOption(o.min_inliers >= 3, owner, "min_inliers must be >= 3");
  RequireOption(o.min_depth_m >= 0.0 && o.max_depth_m > o.min_depth_m, owner,
                "need 0 <= min_depth_m < max_depth_m");
}

inline double ElapsedMs(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

template <typename SolverOptions>
RansacSettings RansacSettingsOf(const SolverOptions& options) {
  RansacSettings settings;
  settings.max_iterations = options.ransac_iterations;
  settings.confidence = options.confidence;
  settings.inlier_threshold_px2 = options.inlier_threshold_px2;
  settings.min_inliers = options.min_inliers;
  settings.min_depth_m = options.min_depth_m;
  settings.max_depth_m = options.max_depth_m;
  settings.seed = options.seed;
  return settings;
}

// A failed result: identity pose, all-false mask, the reason "<failure name>: <details>", the given diagnostics.
PoseSolverResult MakeFailure(SolverFailure failure, const std::string& details, size_t num_correspondences,
                             const SolverDiagnostics& diagnostics = {});
// A successful result: the pose, the mask of `inliers` (indices into the input), the diagnostics with their
// inlier count filled in.
PoseSolverResult MakeSuccess(const Eigen::Isometry3d& cur_from_prev, const std::vector<int>& inliers,
                             size_t num_correspondences, SolverDiagnostics diagnostics);

// Throws std::invalid_argument unless the rig is valid.
void CheckRig(const StereoRig& rig);

}  // namespace cforb
