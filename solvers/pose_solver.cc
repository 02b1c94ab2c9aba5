#include "solvers/pose_solver.h"

namespace cforb {

const char* SolverFailureName(SolverFailure failure) {
  switch (failure) {
    case SolverFailure::kNone: return "none";
    case SolverFailure::kTooFewPoints: return "too few points";
    case SolverFailure::kDegenerate: return "degenerate geometry";
    case SolverFailure::kNoConsensus: return "no consensus";
    case SolverFailure::kNoConvergence: return "no convergence";
  }
  return "unknown";
}

}  // namespace cforb
