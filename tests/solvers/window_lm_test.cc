// The window's built-in Levenberg-Marquardt solver against its reference, Ceres' trust-region solver with
// DENSE_SCHUR on the same problem (SlidingWindowOptions.use_ceres): the same steps, so the same poses, points and
// costs to rounding -- cold (3 iterations), warm (1 iteration), and run to convergence (rejected steps, radius
// updates, the tolerance stops), with gross outliers in Huber's linear region. Then its own contract.
#include "solvers/window_lm.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "solvers/sliding_window_ba.h"
#include "solvers/stereo_geometry.h"
#include "solvers/stereo_reprojection_cost.h"
#include "tests/solvers/synthetic_stereo.h"

namespace cforb {
namespace {

using testing::MakeSyntheticProblem;
using testing::MakeSyntheticSequence;
using testing::SyntheticSequence;

// Frames first..last with every pose after the first one moved by a few centimetres, and every 20th observation
// of a frame shifted by 3-12 px (beyond the 1 px Huber delta).
std::vector<WindowFrame> PerturbedWindow(const SyntheticSequence& sequence, int first, int last) {
  std::vector<WindowFrame> frames;
  for (int k = first; k <= last; ++k) {
    WindowFrame frame{sequence.world_from_cam[k], sequence.observations[k]};
    frame.world_from_cam.translation() += Eigen::Vector3d(0.02, -0.01, 0.04) * (k - first);
    for (size_t i = 0; i < frame.observations.size(); i += 20) {
      const double shift = 3.0 + static_cast<double>((i / 20) % 10);
      frame.observations[i].left += Eigen::Vector2d(shift, -0.5 * shift);
      frame.observations[i].right += Eigen::Vector2d(shift, -0.5 * shift);
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

struct Difference {
  double position_m = 0.0;
  double rotation = 0.0;  // Frobenius norm of the rotation matrices' difference
  double point_m = 0.0;
  double final_cost = 0.0;  // relative
};

Difference Compare(const SlidingWindowResult& a, const SlidingWindowResult& b) {
  Difference d;
  for (size_t k = 0; k < a.world_from_cam.size(); ++k) {
    d.position_m = std::max(d.position_m, (a.world_from_cam[k].translation() - b.world_from_cam[k].translation()).norm());
    d.rotation = std::max(d.rotation, (a.world_from_cam[k].linear() - b.world_from_cam[k].linear()).norm());
  }
  for (const auto& [id, point] : a.point_in_world) {
    const auto it = b.point_in_world.find(id);
    d.point_m = it == b.point_in_world.end() ? INFINITY : std::max(d.point_m, (point - it->second).norm());
  }
  d.final_cost = std::fabs(a.final_cost - b.final_cost) / b.final_cost;
  return d;
}

void ExpectSameAsCeres(const SlidingWindowOptions& options, const std::vector<WindowFrame>& frames,
                       const StereoRig& rig, const std::unordered_map<int64_t, Eigen::Vector3d>* initial_points,
                       const char* what) {
  SlidingWindowOptions ceres_options = options;
  ceres_options.use_ceres = true;
  const SlidingWindowResult built_in = SlidingWindowBA(options).Refine(rig, frames, initial_points);
  const SlidingWindowResult ceres = SlidingWindowBA(ceres_options).Refine(rig, frames, initial_points);
  ASSERT_TRUE(built_in.success) << built_in.failure_reason;
  ASSERT_TRUE(ceres.success) << ceres.failure_reason;
  ASSERT_EQ(built_in.num_points, ceres.num_points);
  ASSERT_EQ(built_in.num_residuals, ceres.num_residuals);
  const Difference d = Compare(built_in, ceres);
  std::printf("%s: %d points, %d residuals, cost %.3f -> %.3f; against Ceres: position %.2e m, rotation %.2e, "
              "points %.2e m, final cost %.2e (relative), initial cost %.2e\n",
              what, built_in.num_points, built_in.num_residuals, built_in.initial_cost, built_in.final_cost,
              d.position_m, d.rotation, d.point_m, d.final_cost,
              std::fabs(built_in.initial_cost - ceres.initial_cost) / ceres.initial_cost);
  EXPECT_LT(built_in.final_cost, built_in.initial_cost);
  // Rounding only: measured at most 8.0e-15 m, 1.1e-16, 9.4e-12 m and 2.8e-15 over the cases below.
  EXPECT_LT(d.position_m, 1e-9);
  EXPECT_LT(d.rotation, 1e-9);
  EXPECT_LT(d.point_m, 1e-7);
  EXPECT_LT(d.final_cost, 1e-9);
  EXPECT_NEAR(built_in.initial_cost, ceres.initial_cost, 1e-9 * ceres.initial_cost);
}

TEST(WindowLmTest, ColdWindowTakesCeresSteps) {
  for (uint64_t seed = 21; seed <= 23; ++seed) {
    const SyntheticSequence sequence = MakeSyntheticSequence(5, 800, 0.5, seed);
    ExpectSameAsCeres(SlidingWindowOptions(), PerturbedWindow(sequence, 0, 4), sequence.rig, nullptr,
                      "cold, 3 iterations");
  }
}

TEST(WindowLmTest, WarmWindowTakesCeresStep) {
  for (uint64_t seed = 24; seed <= 26; ++seed) {
    const SyntheticSequence sequence = MakeSyntheticSequence(6, 800, 0.5, seed);
    const SlidingWindowResult first = SlidingWindowBA().Refine(sequence.rig, PerturbedWindow(sequence, 0, 4));
    ASSERT_TRUE(first.success) << first.failure_reason;
    std::vector<WindowFrame> frames = PerturbedWindow(sequence, 1, 5);
    for (int k = 0; k < 4; ++k) frames[k].world_from_cam = first.world_from_cam[k + 1];
    ExpectSameAsCeres(SlidingWindowOptions(), frames, sequence.rig, &first.point_in_world, "warm, 1 iteration");
  }
}

TEST(WindowLmTest, ConvergedWindowTakesCeresSteps) {
  // Many iterations with the tolerances off: rejected steps and radius updates; then Ceres' default tolerances,
  // which stop the solve without taking the last step.
  for (uint64_t seed = 27; seed <= 28; ++seed) {
    const SyntheticSequence sequence = MakeSyntheticSequence(5, 800, 0.5, seed);
    SlidingWindowOptions options;
    options.max_iterations = 30;
    options.function_tolerance = 1e-15;
    ExpectSameAsCeres(options, PerturbedWindow(sequence, 0, 4), sequence.rig, nullptr, "30 iterations");
    options.function_tolerance = 1e-6;
    ExpectSameAsCeres(options, PerturbedWindow(sequence, 0, 4), sequence.rig, nullptr, "function tolerance 1e-6");
  }
}

// A problem straight from a synthetic window: every track seen twice or more, the points at the truth.
WindowLmProblem ExactProblem(const SyntheticSequence& sequence, int num_frames) {
  WindowLmProblem problem;
  std::unordered_map<int64_t, std::vector<WindowLmProblem::Residual>> tracks;
  for (int k = 0; k < num_frames; ++k) {
    problem.cam_from_world.push_back(PoseToParameters(sequence.world_from_cam[k].inverse()));
    problem.pose_constant.push_back(k == 0);
    for (const WindowObservation& o : sequence.observations[k]) tracks[o.track_id].push_back({k, o.left, o.right});
  }
  problem.point_begin.push_back(0);
  for (const auto& [id, residuals] : tracks) {
    if (residuals.size() < 2) continue;
    Eigen::Vector3d in_cam;
    const WindowLmProblem::Residual& r = residuals.front();
    if (!TriangulateStereo(sequence.rig, r.left, r.right, &in_cam)) continue;
    problem.points.push_back(sequence.world_from_cam[r.pose] * in_cam);
    problem.residuals.insert(problem.residuals.end(), residuals.begin(), residuals.end());
    problem.point_begin.push_back(static_cast<int>(problem.residuals.size()));
  }
  return problem;
}

TEST(WindowLmTest, ExactDataStaysPut) {
  const SyntheticSequence sequence = MakeSyntheticSequence(4, 600, 0.0, 31);
  WindowLmProblem problem = ExactProblem(sequence, 4);
  const WindowLmProblem before = problem;
  const WindowLmSummary summary = SolveWindowLm(sequence.rig, WindowLmOptions(), &problem);
  ASSERT_TRUE(summary.usable) << summary.message;
  EXPECT_LT(summary.initial_cost, 1e-12);
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  EXPECT_EQ(problem.cam_from_world[0], before.cam_from_world[0]);  // constant
  for (size_t k = 0; k < problem.cam_from_world.size(); ++k) {
    for (int j = 0; j < 7; ++j) EXPECT_NEAR(problem.cam_from_world[k][j], before.cam_from_world[k][j], 1e-9);
  }
}

TEST(WindowLmTest, ConstantPosesStayAndFreePosesMove) {
  const SyntheticSequence sequence = MakeSyntheticSequence(4, 600, 0.5, 32);
  WindowLmProblem problem = ExactProblem(sequence, 4);
  problem.pose_constant = {1, 0, 1, 0};
  for (int k : {1, 3}) problem.cam_from_world[k][4] += 0.05;  // 5 cm off in x
  const WindowLmProblem before = problem;
  WindowLmOptions options;
  options.max_iterations = 10;
  const WindowLmSummary summary = SolveWindowLm(sequence.rig, options, &problem);
  ASSERT_TRUE(summary.usable) << summary.message;
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GE(summary.num_successful_steps, 1);
  EXPECT_EQ(problem.cam_from_world[0], before.cam_from_world[0]);
  EXPECT_EQ(problem.cam_from_world[2], before.cam_from_world[2]);
  for (int k : {1, 3}) {  // back near the truth (noise 0.5 px: measured within 4 mm)
    const Eigen::Vector3d truth = sequence.world_from_cam[k].inverse().translation();
    EXPECT_NEAR(problem.cam_from_world[k][4], truth.x(), 0.01);
  }
}

// Every point constant: a pose-only problem, as Ceres solves it with the points as data (StereoReprojectionPoseCost,
// DENSE_QR, the pose the only parameter block, so x_norm covers its 7 parameters only).
TEST(WindowLmTest, ConstantPointsAreDataAsInCeres) {
  for (uint64_t seed = 41; seed <= 44; ++seed) {
    testing::SyntheticOptions synthetic;
    synthetic.seed = seed;
    const testing::SyntheticProblem truth = MakeSyntheticProblem(synthetic);
    Eigen::Isometry3d start = truth.cur_from_prev;
    start.translation() += Eigen::Vector3d(0.05, -0.02, 0.1);
    WindowLmProblem problem;
    problem.cam_from_world = {PoseToParameters(start)};
    problem.pose_constant = {0};
    problem.point_begin = {0};
    std::array<double, 7> ceres_pose = problem.cam_from_world[0];
    ceres::HuberLoss huber(1.0);
    PoseManifold pose_manifold;
    ceres::Problem ceres_problem(BorrowedLossAndManifold());
    for (size_t i = 0; i < truth.correspondences.size(); ++i) {
      const StereoCorrespondence& c = truth.correspondences[i];
      // Every 15th observation 3 px off: Huber's linear part.
      const Eigen::Vector2d shift = i % 15 == 0 ? Eigen::Vector2d(3.0, 0.0) : Eigen::Vector2d::Zero();
      problem.points.push_back(c.point_in_prev);
      problem.point_constant.push_back(1);
      problem.residuals.push_back({0, c.left_in_cur + shift, c.right_in_cur + shift});
      problem.point_begin.push_back(static_cast<int>(problem.residuals.size()));
      ceres_problem.AddResidualBlock(
          StereoReprojectionPoseCost::Create(truth.rig, c.point_in_prev, c.left_in_cur + shift, c.right_in_cur + shift),
          &huber, ceres_pose.data());
    }
    ceres_problem.SetManifold(ceres_pose.data(), &pose_manifold);
    const std::vector<Eigen::Vector3d> points_before = problem.points;
    WindowLmOptions options;
    options.max_iterations = 20;
    options.function_tolerance = seed % 2 == 0 ? 1e-6 : 1e-15;  // Ceres' stop, or run into the parameter tolerance
    const WindowLmSummary summary = SolveWindowLm(truth.rig, options, &problem);
    ceres::Solver::Options solver_options;
    solver_options.linear_solver_type = ceres::DENSE_QR;
    solver_options.max_num_iterations = options.max_iterations;
    solver_options.function_tolerance = options.function_tolerance;
    solver_options.logging_type = ceres::SILENT;
    ceres::Solver::Summary ceres_summary;
    ceres::Solve(solver_options, &ceres_problem, &ceres_summary);

    ASSERT_TRUE(summary.usable) << summary.message;
    EXPECT_EQ(problem.points, points_before);  // bit for bit
    EXPECT_EQ(1 + summary.num_successful_steps + summary.num_unsuccessful_steps,
              ceres_summary.num_successful_steps + ceres_summary.num_unsuccessful_steps)
        << summary.message << " / " << ceres_summary.message;
    EXPECT_EQ(summary.num_successful_steps + 1, ceres_summary.num_successful_steps);
    double worst = 0.0;
    for (int j = 0; j < 7; ++j) worst = std::max(worst, std::fabs(problem.cam_from_world[0][j] - ceres_pose[j]));
    std::printf("seed %d: %d iterations (%s); against Ceres: parameters %.2e, final cost %.2e (relative)\n",
                static_cast<int>(seed), summary.num_iterations, summary.message.c_str(), worst,
                std::fabs(summary.final_cost - ceres_summary.final_cost) / ceres_summary.final_cost);
    // Rounding only: measured at most 4.4e-16 on the parameters and 3.3e-15 on the final cost.
    EXPECT_LT(worst, 1e-10);
    EXPECT_NEAR(summary.final_cost, ceres_summary.final_cost, 1e-12 * ceres_summary.final_cost);
    EXPECT_NEAR(summary.initial_cost, ceres_summary.initial_cost, 1e-12 * ceres_summary.initial_cost);
  }
}

TEST(WindowLmTest, Failures) {
  const SyntheticSequence sequence = MakeSyntheticSequence(3, 400, 0.5, 33);
  WindowLmProblem problem = ExactProblem(sequence, 3);
  problem.points[0] = sequence.world_from_cam[0] * Eigen::Vector3d(0.0, 0.0, -5.0);  // behind the first camera
  const WindowLmProblem before = problem;
  const WindowLmSummary behind = SolveWindowLm(sequence.rig, WindowLmOptions(), &problem);
  EXPECT_FALSE(behind.usable);
  EXPECT_NE(behind.message.find("behind"), std::string::npos) << behind.message;
  EXPECT_EQ(problem.points[1], before.points[1]);  // untouched

  problem.point_constant.assign(problem.points.size() - 1, 0);  // neither empty nor one per point
  EXPECT_FALSE(SolveWindowLm(sequence.rig, WindowLmOptions(), &problem).usable);
  problem.point_constant.clear();
  problem.point_begin.pop_back();
  EXPECT_FALSE(SolveWindowLm(sequence.rig, WindowLmOptions(), &problem).usable);

  WindowLmOptions bad;
  bad.max_iterations = 0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = WindowLmOptions();
  bad.huber_delta_px = 0.0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
  bad = WindowLmOptions();
  bad.min_relative_decrease = 1.0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
