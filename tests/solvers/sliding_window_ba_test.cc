// The window bundle adjustment on a synthetic 20-frame drive (sigma = 0.5 px, ~500 tracks a frame): it must
// beat frame-to-frame chaining of CeresRansac; exact data must stay put; the gauge, the track filter, failures.
#include "solvers/sliding_window_ba.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "solvers/ceres_ransac.h"
#include "tests/solvers/synthetic_stereo.h"

namespace cforb {
namespace {

using testing::CorrespondencesBetween;
using testing::MakeSyntheticSequence;
using testing::SyntheticSequence;

std::vector<WindowFrame> Window(const SyntheticSequence& sequence, const std::vector<Eigen::Isometry3d>& poses,
                                int first, int last) {
  std::vector<WindowFrame> frames;
  for (int k = first; k <= last; ++k) frames.push_back({poses[k], sequence.observations[k]});
  return frames;
}

double MeanPositionError(const std::vector<Eigen::Isometry3d>& estimate, const std::vector<Eigen::Isometry3d>& truth) {
  double sum = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) sum += (estimate[k].translation() - truth[k].translation()).norm();
  return sum / static_cast<double>(truth.size());
}

TEST(SlidingWindowBATest, LowersTrajectoryErrorVersusFrameToFrame) {
  constexpr int kFrames = 20;
  double sum_ratio = 0.0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const SyntheticSequence sequence = MakeSyntheticSequence(kFrames, 800, 0.5, seed);
    CeresRansac solver;
    std::vector<Eigen::Isometry3d> chained = {sequence.world_from_cam[0]};
    std::vector<Eigen::Isometry3d> windowed = {sequence.world_from_cam[0]};
    SlidingWindowOptions options;
    const SlidingWindowBA ba(options);
    std::unordered_map<int64_t, Eigen::Vector3d> points;  // the previous window's, as StereoOdometry passes them
    for (int k = 1; k < kFrames; ++k) {
      const PoseSolverResult f2f = solver.Solve(sequence.rig, CorrespondencesBetween(sequence, k - 1, k));
      ASSERT_TRUE(f2f.success) << f2f.failure_reason;
      const Eigen::Isometry3d prev_from_cur = f2f.cur_from_prev.inverse();
      chained.push_back(chained[k - 1] * prev_from_cur);
      // As a pipeline would: chain the new frame onto the refined previous one, then refine the window.
      windowed.push_back(windowed[k - 1] * prev_from_cur);
      const int first = std::max(0, k - options.window_size + 1);
      const SlidingWindowResult result = ba.Refine(sequence.rig, Window(sequence, windowed, first, k), &points);
      ASSERT_TRUE(result.success) << result.failure_reason;
      EXPECT_LE(result.final_cost, result.initial_cost);
      if (k >= 2) EXPECT_GT(result.num_warm_points, result.num_points / 2);
      points = result.point_in_world;
      for (int j = first; j <= k; ++j) windowed[j] = result.world_from_cam[j - first];
    }
    const double f2f_error = MeanPositionError(chained, sequence.world_from_cam);
    const double ba_error = MeanPositionError(windowed, sequence.world_from_cam);
    std::printf("seed %d: mean position error frame-to-frame %.4f m, window BA %.4f m, ratio %.3f\n",
                static_cast<int>(seed), f2f_error, ba_error, ba_error / f2f_error);
    // Measured ratios 0.548, 0.237, 0.374 (mean 0.386) with CeresRansac's defaults (points held fixed) and the
    // warm start (0.587, 0.270, 0.373 cold with 3 iterations, before issue 15's warm start).
    EXPECT_LT(ba_error / f2f_error, 0.75);
    sum_ratio += ba_error / f2f_error;
  }
  EXPECT_LT(sum_ratio / 3.0, 0.55);
}

// The pipeline's warm start: window 1..5 after window 0..4 was refined, the previous points as initial points, the
// newest pose chained from a frame-to-frame motion with a 5 cm, 0.1 deg error. Against the same window refined cold
// to convergence (seeds 11-13, measured): one warm iteration (the default) ends 2.6-2.9 % above the converged cost
// and within 2.0-3.2 mm of its poses, one cold iteration 10-11 % above; two warm iterations within 0.6-0.9 mm,
// 0.1 % above. (One iteration is not convergence; on KITTI and the synthetic street it is as accurate as the cold
// 3-iteration window or better, because the warm points carry the frames that left the window: docs/results.md.)
TEST(SlidingWindowBATest, WarmStartOneIterationNearsAConvergedColdWindow) {
  for (uint64_t seed = 11; seed <= 13; ++seed) {
    const SyntheticSequence sequence = MakeSyntheticSequence(6, 800, 0.5, seed);
    std::vector<Eigen::Isometry3d> poses = sequence.world_from_cam;
    for (int k = 1; k < 6; ++k) poses[k].translation() += Eigen::Vector3d(0.02, -0.01, 0.04) * k;
    const SlidingWindowResult first = SlidingWindowBA().Refine(sequence.rig, Window(sequence, poses, 0, 4));
    ASSERT_TRUE(first.success) << first.failure_reason;
    for (int k = 0; k < 5; ++k) poses[k] = first.world_from_cam[k];
    // The newest pose: the refined previous one moved by the true motion and a 5 cm, 0.1 deg error.
    poses[5] = poses[4] * sequence.world_from_cam[4].inverse() * sequence.world_from_cam[5] *
               Eigen::Translation3d(0.03, 0.0, 0.04) * Eigen::AngleAxisd(0.1 * M_PI / 180.0, Eigen::Vector3d::UnitY());
    const auto frames = Window(sequence, poses, 1, 5);

    SlidingWindowOptions converged_options;
    converged_options.max_iterations = 50;
    converged_options.function_tolerance = 1e-12;
    const SlidingWindowResult converged = SlidingWindowBA(converged_options).Refine(sequence.rig, frames);
    const SlidingWindowResult warm = SlidingWindowBA().Refine(sequence.rig, frames, &first.point_in_world);
    SlidingWindowOptions cold1_options;
    cold1_options.max_iterations = 1;
    const SlidingWindowResult cold1 = SlidingWindowBA(cold1_options).Refine(sequence.rig, frames);
    ASSERT_TRUE(converged.success && warm.success && cold1.success);
    EXPECT_GT(warm.num_warm_points, warm.num_points / 2);
    EXPECT_EQ(cold1.num_warm_points, 0);
    const SlidingWindowResult cold3 = SlidingWindowBA().Refine(sequence.rig, frames);  // cold: max_iterations 3
    SlidingWindowOptions warm2_options;
    warm2_options.warm_max_iterations = 2;
    const SlidingWindowResult warm2 = SlidingWindowBA(warm2_options).Refine(sequence.rig, frames, &first.point_in_world);
    ASSERT_TRUE(cold3.success && warm2.success);
    auto max_difference = [&](const SlidingWindowResult& a, const std::vector<Eigen::Isometry3d>& b, int offset) {
      double d = 0.0;
      for (int k = 1; k < 5; ++k) d = std::max(d, (a.world_from_cam[k].translation() - b[k + offset].translation()).norm());
      return d;
    };
    const double warm_error = max_difference(warm, converged.world_from_cam, 0);
    const double cold1_error = max_difference(cold1, converged.world_from_cam, 0);
    std::printf("seed %d: max position difference to the converged cold window: warm 1 it. %.2e m, cold 1 it. %.2e "
                "m, cold 3 it. %.2e m; to the truth: converged %.2e, warm %.2e, cold1 %.2e, cold3 %.2e m; final cost "
                "converged %.1f warm %.1f cold1 %.1f cold3 %.1f; warm 2 it.: %.2e m to converged, cost %.1f\n",
                static_cast<int>(seed), warm_error, cold1_error, max_difference(cold3, converged.world_from_cam, 0),
                max_difference(converged, sequence.world_from_cam, 1), max_difference(warm, sequence.world_from_cam, 1),
                max_difference(cold1, sequence.world_from_cam, 1), max_difference(cold3, sequence.world_from_cam, 1),
                converged.final_cost, warm.final_cost, cold1.final_cost, cold3.final_cost,
                max_difference(warm2, converged.world_from_cam, 0), warm2.final_cost);
    EXPECT_LT(warm.final_cost, cold1.final_cost);
    EXPECT_LT(warm.final_cost, 1.05 * converged.final_cost);
    EXPECT_LT(warm_error, 5e-3);
    EXPECT_LT(warm2.final_cost, 1.005 * converged.final_cost);
    EXPECT_LT(max_difference(warm2, converged.world_from_cam, 0), 1.5e-3);
  }
}

TEST(SlidingWindowBATest, ExactDataStaysPut) {
  const SyntheticSequence sequence = MakeSyntheticSequence(5, 800, 0.0, 4);
  const SlidingWindowResult result =
      SlidingWindowBA().Refine(sequence.rig, Window(sequence, sequence.world_from_cam, 0, 4));
  ASSERT_TRUE(result.success) << result.failure_reason;
  EXPECT_LT(result.final_cost, 1e-12);
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT((result.world_from_cam[k].matrix() - sequence.world_from_cam[k].matrix()).norm(), 1e-6);
  }
}

TEST(SlidingWindowBATest, FixesTheOldestPoseAndKeepsTracksSeenTwice) {
  const SyntheticSequence sequence = MakeSyntheticSequence(5, 800, 0.5, 6);
  std::vector<Eigen::Isometry3d> poses = sequence.world_from_cam;
  for (int k = 1; k < 5; ++k) poses[k].translation() += Eigen::Vector3d(0.05, -0.02, 0.1) * k;
  const SlidingWindowResult result = SlidingWindowBA().Refine(sequence.rig, Window(sequence, poses, 0, 4));
  ASSERT_TRUE(result.success) << result.failure_reason;
  EXPECT_EQ(result.world_from_cam[0].matrix(), poses[0].matrix());
  // The perturbation (up to 0.45 m) is undone to the noise level.
  for (int k = 1; k < 5; ++k) {
    EXPECT_LT((result.world_from_cam[k].translation() - sequence.world_from_cam[k].translation()).norm(), 0.05);
  }
  std::unordered_map<int64_t, int> frames_seen;
  int observations_of_kept = 0;
  for (int k = 0; k < 5; ++k) {
    for (const WindowObservation& o : sequence.observations[k]) ++frames_seen[o.track_id];
  }
  int shared = 0;
  for (const auto& [id, count] : frames_seen) {
    if (count >= 2) {
      ++shared;
      observations_of_kept += count;
    }
  }
  EXPECT_EQ(result.num_points, shared);
  EXPECT_EQ(static_cast<int>(result.point_in_world.size()), shared);
  EXPECT_EQ(result.num_residuals, observations_of_kept);
}

TEST(SlidingWindowBATest, SparseSchurAgreesWithDense) {
  const SyntheticSequence sequence = MakeSyntheticSequence(5, 800, 0.5, 8);
  SlidingWindowOptions sparse_options;
  sparse_options.use_sparse_schur = true;
  const auto frames = Window(sequence, sequence.world_from_cam, 0, 4);
  const SlidingWindowResult dense = SlidingWindowBA().Refine(sequence.rig, frames);
  const SlidingWindowResult sparse = SlidingWindowBA(sparse_options).Refine(sequence.rig, frames);
  ASSERT_TRUE(dense.success && sparse.success);
  EXPECT_NEAR(dense.final_cost, sparse.final_cost, 1e-6 * dense.final_cost);
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT((dense.world_from_cam[k].matrix() - sparse.world_from_cam[k].matrix()).norm(), 1e-6);
  }
}

TEST(SlidingWindowBATest, Failures) {
  const SyntheticSequence sequence = MakeSyntheticSequence(3, 800, 0.5, 9);
  const SlidingWindowBA ba;
  const SlidingWindowResult one = ba.Refine(sequence.rig, Window(sequence, sequence.world_from_cam, 0, 0));
  EXPECT_FALSE(one.success);
  EXPECT_NE(one.failure_reason.find("at least 2 frames"), std::string::npos) << one.failure_reason;
  ASSERT_EQ(one.world_from_cam.size(), 1u);

  // Distinct track ids in every frame: nothing ties the poses together.
  std::vector<WindowFrame> frames = Window(sequence, sequence.world_from_cam, 0, 2);
  for (size_t k = 0; k < frames.size(); ++k) {
    for (WindowObservation& o : frames[k].observations) o.track_id += 100000 * static_cast<int64_t>(k);
  }
  const SlidingWindowResult unshared = ba.Refine(sequence.rig, frames);
  EXPECT_FALSE(unshared.success);
  EXPECT_NE(unshared.failure_reason.find("no track"), std::string::npos) << unshared.failure_reason;
  ASSERT_EQ(unshared.world_from_cam.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_EQ(unshared.world_from_cam[k].matrix(), frames[k].world_from_cam.matrix());

  SlidingWindowOptions bad;
  bad.min_track_frames = 1;
  EXPECT_THROW(SlidingWindowBA{bad}, std::invalid_argument);
  bad = SlidingWindowOptions();
  bad.huber_delta_px = -1.0;
  EXPECT_THROW(bad.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
