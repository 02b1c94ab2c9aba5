#pragma once
// The common face of the frame-to-frame pose solvers (GaussNewtonRansac, CeresRansac).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "solvers/correspondence.h"
#include "solvers/stereo_rig.h"

namespace cforb {

enum class SolverFailure {
  kNone = 0,
  kTooFewPoints,    // fewer than the minimal sample, or fewer valid points (in front, finite) than that
  kDegenerate,      // no non-degenerate minimal sample (collinear points, all at infinity)
  kNoConsensus,     // no hypothesis reached the minimum inlier count
  kNoConvergence,   // the refinement diverged or produced a non-finite pose
};
const char* SolverFailureName(SolverFailure failure);

struct SolverDiagnostics {
  int hypotheses = 0;        // minimal samples tried
  int iterations = 0;        // refinement iterations of the final solve
  double final_cost = 0.0;   // robust cost of the final solve (sum over inliers)
  int inliers = 0;
  double ms = 0.0;           // wall time of Solve()
};

struct PoseSolverResult {
  bool success = false;
  SolverFailure failure = SolverFailure::kNone;
  std::string failure_reason;                          // human-readable, empty on success
  Eigen::Isometry3d cur_from_prev = Eigen::Isometry3d::Identity();  // never NaN; identity on failure
  std::vector<bool> inliers;                           // one per input correspondence
  SolverDiagnostics diagnostics;
};

class PoseSolver {
 public:
  virtual ~PoseSolver() = default;
  // `prior_cur_from_prev`, when given (e.g. constant velocity), seeds the solve and is added as a hypothesis.
  virtual PoseSolverResult Solve(const StereoRig& rig, const Correspondences& correspondences,
                                 const std::optional<Eigen::Isometry3d>& prior_cur_from_prev = std::nullopt) = 0;
};

}  // namespace cforb
