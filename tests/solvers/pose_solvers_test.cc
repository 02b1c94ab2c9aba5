// Both frame-to-frame solvers on synthetic KITTI-like problems (sigma = 0.5 px on both frames, 300 points,
// 0 / 30 / 50 % mismatches, several seeds), their determinism, the prior, and their failures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <tuple>

#include "solvers/ceres_ransac.h"
#include "solvers/gauss_newton_ransac.h"
#include "solvers/stereo_geometry.h"
#include "tests/solvers/synthetic_stereo.h"

namespace cforb {
namespace {

using testing::KittiLikeCurFromPrev;
using testing::KittiRig;
using testing::MakeSyntheticProblem;
using testing::RotationErrorDeg;
using testing::SyntheticOptions;
using testing::SyntheticProblem;

enum class Kind { kGaussNewton, kCeres };

std::unique_ptr<PoseSolver> MakeSolver(Kind kind, uint64_t seed = 0, int ransac_iterations = 200) {
  if (kind == Kind::kGaussNewton) {
    GaussNewtonRansacOptions options;
    options.seed = seed;
    options.ransac_iterations = ransac_iterations;
    return std::make_unique<GaussNewtonRansac>(options);
  }
  CeresRansacOptions options;
  options.seed = seed;
  options.ransac_iterations = ransac_iterations;
  return std::make_unique<CeresRansac>(options);
}

std::string KindName(Kind kind) { return kind == Kind::kGaussNewton ? "GaussNewtonRansac" : "CeresRansac"; }

void ExpectFinite(const PoseSolverResult& result) {
  EXPECT_TRUE(result.cur_from_prev.matrix().allFinite());
  EXPECT_TRUE(std::isfinite(result.diagnostics.final_cost));
}

class AccuracyTest : public ::testing::TestWithParam<std::tuple<Kind, double>> {};

TEST_P(AccuracyTest, RecoversTheMotionAndTheInliers) {
  const auto [kind, outlier_ratio] = GetParam();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    SyntheticOptions synthetic;
    // 500 points: over 30 seeds at 300 points the paper's unweighted GN reaches 1.1 % translation error
    // (rms 0.4 %); at 500 its worst is 0.73 % and CeresRansac's 0.56 %.
    synthetic.num_points = 500;
    synthetic.outlier_ratio = outlier_ratio;
    synthetic.seed = seed;
    const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
    const PoseSolverResult result = MakeSolver(kind, seed)->Solve(problem.rig, problem.correspondences);
    ASSERT_TRUE(result.success) << result.failure_reason;
    ExpectFinite(result);

    const double rotation_deg = RotationErrorDeg(result.cur_from_prev, problem.cur_from_prev);
    const double translation_error = (result.cur_from_prev.translation() - problem.cur_from_prev.translation()).norm() /
                                     problem.cur_from_prev.translation().norm();
    int true_positive = 0, flagged = 0, actual = 0;
    for (size_t i = 0; i < problem.is_inlier.size(); ++i) {
      flagged += result.inliers[i];
      actual += problem.is_inlier[i];
      true_positive += result.inliers[i] && problem.is_inlier[i];
    }
    const double precision = static_cast<double>(true_positive) / flagged;
    const double recall = static_cast<double>(true_positive) / actual;
    std::printf(
        "%s outliers %.0f%% seed %d: rot %.4f deg, trans %.3f %%, precision %.4f, recall %.4f, "
        "hypotheses %d, %.2f ms\n",
        KindName(kind).c_str(), 100 * outlier_ratio, static_cast<int>(seed), rotation_deg, 100 * translation_error,
        precision, recall, result.diagnostics.hypotheses, result.diagnostics.ms);
    EXPECT_LT(rotation_deg, 0.05) << "seed " << seed;
    EXPECT_LT(translation_error, 0.01) << "seed " << seed;
    EXPECT_GT(precision, 0.95) << "seed " << seed;
    EXPECT_GT(recall, 0.95) << "seed " << seed;
    EXPECT_EQ(result.diagnostics.inliers, flagged);
    EXPECT_GE(result.diagnostics.hypotheses, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, AccuracyTest,
                         ::testing::Combine(::testing::Values(Kind::kGaussNewton, Kind::kCeres),
                                            ::testing::Values(0.0, 0.3, 0.5)),
                         [](const auto& info) {
                           return KindName(std::get<0>(info.param)) + "_outliers" +
                                  std::to_string(static_cast<int>(std::lround(100 * std::get<1>(info.param))));
                         });

TEST(InlierThresholdTest, DefaultKeepsTheTrueInliersAtSigmaHalfPixel) {
  // Definition 1 errors of true inliers at the true motion, sigma = 0.5 px on both frames.
  std::vector<double> errors;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    SyntheticOptions synthetic;
    synthetic.seed = seed;
    const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
    for (const StereoCorrespondence& c : problem.correspondences) {
      errors.push_back(SquaredReprojectionError(problem.rig, problem.cur_from_prev, c));
    }
  }
  const double threshold = CeresRansacOptions().inlier_threshold_px2;
  EXPECT_EQ(threshold, GaussNewtonRansacOptions().inlier_threshold_px2);
  const double kept =
      static_cast<double>(std::count_if(errors.begin(), errors.end(), [&](double e) { return e < threshold; })) /
      errors.size();
  std::printf("true inliers below %.1f px^2: %.4f\n", threshold, kept);
  EXPECT_GT(kept, 0.985);  // measured 0.9903
}

class SolverTest : public ::testing::TestWithParam<Kind> {};

TEST_P(SolverTest, SameSeedSameAnswer) {
  SyntheticOptions synthetic;
  synthetic.outlier_ratio = 0.3;
  const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
  const PoseSolverResult a = MakeSolver(GetParam(), 42)->Solve(problem.rig, problem.correspondences);
  const PoseSolverResult b = MakeSolver(GetParam(), 42)->Solve(problem.rig, problem.correspondences);
  ASSERT_TRUE(a.success && b.success);
  EXPECT_EQ(a.cur_from_prev.matrix(), b.cur_from_prev.matrix());
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_EQ(a.diagnostics.hypotheses, b.diagnostics.hypotheses);
}

TEST_P(SolverTest, ThePriorIsAHypothesis) {
  SyntheticOptions synthetic;
  synthetic.outlier_ratio = 0.5;
  const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
  // One minimal sample at 50 % mismatches is clean one time in eight: the prior has to carry the solve.
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const PoseSolverResult with =
        MakeSolver(GetParam(), seed, 1)->Solve(problem.rig, problem.correspondences, problem.cur_from_prev);
    ASSERT_TRUE(with.success) << with.failure_reason;
    EXPECT_GE(with.diagnostics.hypotheses, 1);  // the prior, and the sample when its minimal solve converged
    EXPECT_LE(with.diagnostics.hypotheses, 2);
    EXPECT_LT(RotationErrorDeg(with.cur_from_prev, problem.cur_from_prev), 0.05);
  }
  if (GetParam() == Kind::kCeres) {
    // With the exact motion scored first, the early exit needs far fewer samples.
    const PoseSolverResult without = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
    const PoseSolverResult with =
        MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences, problem.cur_from_prev);
    EXPECT_LT(with.diagnostics.hypotheses, without.diagnostics.hypotheses);
  }
}

TEST_P(SolverTest, RecoversALargeRotation) {
  // 10 deg of yaw in one frame (a sharp turn at a low frame rate): far from the identity start.
  Eigen::Isometry3d prev_from_cur = Eigen::Isometry3d::Identity();
  prev_from_cur.linear() = Eigen::AngleAxisd(10.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  prev_from_cur.translation() = Eigen::Vector3d(0.1, 0.0, 1.0);
  SyntheticOptions synthetic;
  synthetic.outlier_ratio = 0.3;
  const SyntheticProblem problem = MakeSyntheticProblem(synthetic, prev_from_cur.inverse());
  const PoseSolverResult result = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
  ASSERT_TRUE(result.success) << result.failure_reason;
  EXPECT_LT(RotationErrorDeg(result.cur_from_prev, problem.cur_from_prev), 0.05);
}

TEST_P(SolverTest, TooFewPoints) {
  SyntheticOptions synthetic;
  synthetic.num_points = 2;
  const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
  const PoseSolverResult result = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, SolverFailure::kTooFewPoints);
  EXPECT_NE(result.failure_reason.find("2 correspondences"), std::string::npos) << result.failure_reason;
  EXPECT_TRUE(result.cur_from_prev.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(result.inliers, std::vector<bool>(2, false));

  EXPECT_EQ(MakeSolver(GetParam())->Solve(problem.rig, {}).failure, SolverFailure::kTooFewPoints);
}

TEST_P(SolverTest, CollinearPointsAreDegenerate) {
  SyntheticProblem problem = MakeSyntheticProblem(SyntheticOptions());
  // Move every point onto one line (a lamp post, a kerb), observations consistent with the true motion.
  for (size_t i = 0; i < problem.correspondences.size(); ++i) {
    StereoCorrespondence& c = problem.correspondences[i];
    c.point_in_prev = Eigen::Vector3d(1.0, 0.5, 5.0) + 0.1 * static_cast<double>(i) * Eigen::Vector3d(0.1, 0.0, 1.0);
    const Eigen::Vector3d in_cur = problem.cur_from_prev * c.point_in_prev;
    ProjectStereo(problem.rig, in_cur.data(), c.left_in_cur.data(), c.right_in_cur.data());
  }
  const PoseSolverResult result = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, SolverFailure::kDegenerate);
  EXPECT_NE(result.failure_reason.find("collinear"), std::string::npos) << result.failure_reason;
  ExpectFinite(result);
}

TEST_P(SolverTest, PointsAtInfinityAreDegenerate) {
  SyntheticProblem problem = MakeSyntheticProblem(SyntheticOptions());
  for (size_t i = 0; i < problem.correspondences.size(); ++i) {
    StereoCorrespondence& c = problem.correspondences[i];
    // Zero disparity triangulates to infinite depth; a tiny one to 1e5 m: half of each.
    const double scale = i % 2 == 0 ? std::numeric_limits<double>::infinity() : 1e5 / c.point_in_prev.z();
    c.point_in_prev *= scale;
  }
  const PoseSolverResult result = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, SolverFailure::kDegenerate);
  EXPECT_NE(result.failure_reason.find("at infinity"), std::string::npos) << result.failure_reason;
  ExpectFinite(result);
}

TEST_P(SolverTest, PointsBehindTheCameraAreTooFew) {
  SyntheticProblem problem = MakeSyntheticProblem(SyntheticOptions());
  for (StereoCorrespondence& c : problem.correspondences) c.point_in_prev.z() = -c.point_in_prev.z();
  problem.correspondences[0].point_in_prev = Eigen::Vector3d::Constant(std::nan(""));
  const PoseSolverResult result = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, SolverFailure::kTooFewPoints);
  EXPECT_NE(result.failure_reason.find("299 behind the camera"), std::string::npos) << result.failure_reason;
  EXPECT_NE(result.failure_reason.find("1 non-finite"), std::string::npos) << result.failure_reason;
  ExpectFinite(result);
}

TEST_P(SolverTest, AllMismatchesGiveNoConsensus) {
  SyntheticOptions synthetic;
  synthetic.outlier_ratio = 1.0;
  const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
  const PoseSolverResult result = MakeSolver(GetParam())->Solve(problem.rig, problem.correspondences);
  EXPECT_FALSE(result.success);
  EXPECT_EQ(result.failure, SolverFailure::kNoConsensus) << result.failure_reason;
  ExpectFinite(result);
}

INSTANTIATE_TEST_SUITE_P(Solvers, SolverTest, ::testing::Values(Kind::kGaussNewton, Kind::kCeres),
                         [](const auto& info) { return KindName(info.param); });

TEST(OptionsTest, CheckRejectsBadValues) {
  GaussNewtonRansacOptions gn;
  gn.ransac_iterations = 0;
  EXPECT_THROW(GaussNewtonRansac{gn}, std::invalid_argument);
  CeresRansacOptions ceres;
  ceres.huber_delta_px = 0.0;
  EXPECT_THROW(CeresRansac{ceres}, std::invalid_argument);
  ceres = CeresRansacOptions();
  ceres.inlier_threshold_px2 = -1.0;
  EXPECT_THROW(ceres.Check(), std::invalid_argument);
  ceres = CeresRansacOptions();
  ceres.function_tolerance = 0.0;
  EXPECT_THROW(ceres.Check(), std::invalid_argument);
  EXPECT_NO_THROW(CeresRansacOptions().Check());
  EXPECT_NO_THROW(GaussNewtonRansacOptions().Check());
}

TEST(OptionsTest, InvalidRigThrows) {
  const SyntheticProblem problem = MakeSyntheticProblem(SyntheticOptions());
  StereoRig rig = problem.rig;
  rig.baseline = 0.0;
  CeresRansac solver;
  EXPECT_THROW(solver.Solve(rig, problem.correspondences), std::invalid_argument);
}

TEST(CeresRansacTest, RefiningThePointsLowersTheTranslationError) {
  // Two-view BA uses the previous-frame observations the points came from; holding the points fixed trusts
  // their noisy depths.
  double fixed_sq = 0.0, refined_sq = 0.0;
  constexpr int kSeeds = 10;
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    SyntheticOptions synthetic;
    synthetic.outlier_ratio = 0.3;
    synthetic.seed = seed;
    const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
    CeresRansacOptions options;
    const PoseSolverResult fixed = CeresRansac(options).Solve(problem.rig, problem.correspondences);
    options.refine_points = true;
    const PoseSolverResult refined = CeresRansac(options).Solve(problem.rig, problem.correspondences);
    ASSERT_TRUE(fixed.success && refined.success);
    fixed_sq += (fixed.cur_from_prev.translation() - problem.cur_from_prev.translation()).squaredNorm();
    refined_sq += (refined.cur_from_prev.translation() - problem.cur_from_prev.translation()).squaredNorm();
  }
  const double fixed_rms = std::sqrt(fixed_sq / kSeeds), refined_rms = std::sqrt(refined_sq / kSeeds);
  std::printf("300 points, 30 %% outliers, %d seeds: translation rms %.2f mm fixed points, %.2f mm refined\n", kSeeds,
              1e3 * fixed_rms, 1e3 * refined_rms);
  EXPECT_LT(refined_rms, 0.9 * fixed_rms);
}

TEST(CeresRansacTest, GaussNewtonHypothesesAlsoWork) {
  SyntheticOptions synthetic;
  synthetic.outlier_ratio = 0.3;
  const SyntheticProblem problem = MakeSyntheticProblem(synthetic);
  CeresRansacOptions options;
  options.hypothesis = CeresRansacOptions::Hypothesis::kGaussNewton;
  const PoseSolverResult result = CeresRansac(options).Solve(problem.rig, problem.correspondences);
  ASSERT_TRUE(result.success) << result.failure_reason;
  EXPECT_LT(RotationErrorDeg(result.cur_from_prev, problem.cur_from_prev), 0.05);
}

}  // namespace
}  // namespace cforb
