// CeresRansac's refinement by SolveWindowLm (the default) against its reference, Ceres (use_ceres): the same RANSAC
// and local optimisation, so the same inliers, then the same trust-region steps, so the same pose, number of
// iterations and final cost to rounding -- with the points fixed (DENSE_QR on the pose) and refined with their
// previous observations (DENSE_SCHUR), at the default stop and run long with the tolerances off.
#include "solvers/ceres_ransac.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/solvers/synthetic_stereo.h"

namespace cforb {
namespace {

using testing::MakeSyntheticProblem;
using testing::SyntheticOptions;
using testing::SyntheticProblem;

// 300 points at 0.5 px, 20 % gross outliers (RANSAC's to reject), and every 10th correspondence moved by
// (1.5, -1) px in both current images: inside the 16 px^2 inlier threshold (6.5 px^2) but beyond the 1 px Huber
// delta, as is much of the 0.5 px noise, so the loss is in its linear part for many residuals.
SyntheticProblem HuberProblem(uint64_t seed) {
  SyntheticOptions synthetic;
  synthetic.outlier_ratio = 0.2;
  synthetic.seed = seed;
  SyntheticProblem problem = MakeSyntheticProblem(synthetic);
  for (size_t i = 0; i < problem.correspondences.size(); i += 10) {
    problem.correspondences[i].left_in_cur += Eigen::Vector2d(1.5, -1.0);
    problem.correspondences[i].right_in_cur += Eigen::Vector2d(1.5, -1.0);
  }
  return problem;
}

struct Worst {
  double position_m = 0.0;
  double rotation = 0.0;    // Frobenius norm of the rotation matrices' difference
  double final_cost = 0.0;  // relative
};

void ExpectSameAsCeres(const CeresRansacOptions& options, const char* what) {
  Worst worst;
  int iterations_min = 1000, iterations_max = 0;
  for (uint64_t seed = 1; seed <= 8; ++seed) {
    const SyntheticProblem problem = HuberProblem(seed);
    CeresRansacOptions ceres_options = options;
    ceres_options.use_ceres = true;
    const PoseSolverResult built_in = CeresRansac(options).Solve(problem.rig, problem.correspondences);
    const PoseSolverResult ceres = CeresRansac(ceres_options).Solve(problem.rig, problem.correspondences);
    ASSERT_TRUE(built_in.success) << built_in.failure_reason;
    ASSERT_TRUE(ceres.success) << ceres.failure_reason;
    EXPECT_EQ(built_in.diagnostics.iterations, ceres.diagnostics.iterations) << what << ", seed " << seed;
    EXPECT_EQ(built_in.inliers, ceres.inliers) << what << ", seed " << seed;
    worst.position_m = std::max(worst.position_m,
                                (built_in.cur_from_prev.translation() - ceres.cur_from_prev.translation()).norm());
    worst.rotation = std::max(worst.rotation, (built_in.cur_from_prev.linear() - ceres.cur_from_prev.linear()).norm());
    worst.final_cost = std::max(worst.final_cost, std::fabs(built_in.diagnostics.final_cost -
                                                            ceres.diagnostics.final_cost) / ceres.diagnostics.final_cost);
    iterations_min = std::min(iterations_min, ceres.diagnostics.iterations);
    iterations_max = std::max(iterations_max, ceres.diagnostics.iterations);
  }
  std::printf("%s, 8 seeds: %d-%d iterations; against Ceres at most: position %.2e m, rotation %.2e, final cost "
              "%.2e (relative)\n",
              what, iterations_min, iterations_max, worst.position_m, worst.rotation, worst.final_cost);
  // Rounding only: measured at most 1.7e-15 m, 7.0e-17 and 1.4e-14 over the cases below, the iterations equal.
  EXPECT_LT(worst.position_m, 1e-10);
  EXPECT_LT(worst.rotation, 1e-10);
  EXPECT_LT(worst.final_cost, 1e-12);
}

TEST(CeresRansacRefinementTest, FixedPointsTakeCeresSteps) {
  ExpectSameAsCeres(CeresRansacOptions(), "fixed points, default stop");
}

TEST(CeresRansacRefinementTest, RefinedPointsTakeCeresSteps) {
  CeresRansacOptions options;
  options.refine_points = true;
  ExpectSameAsCeres(options, "refined points, default stop");
}

TEST(CeresRansacRefinementTest, LongSolvesTakeCeresSteps) {
  // The function tolerance off: rejected steps and radius updates until the parameter tolerance or the
  // iteration limit ends the solve.
  CeresRansacOptions options;
  options.solver_iterations = 30;
  options.function_tolerance = 1e-15;
  ExpectSameAsCeres(options, "fixed points, 30 iterations");
  options.refine_points = true;
  ExpectSameAsCeres(options, "refined points, 30 iterations");
}

}  // namespace
}  // namespace cforb
