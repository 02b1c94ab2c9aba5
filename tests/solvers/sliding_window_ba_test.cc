// The window bundle adjustment on a synthetic 20-frame drive (sigma = 0.5 px, ~500 tracks a frame): it must
// beat frame-to-frame chaining of CeresRansac; exact data must stay put; the gauge, the track filter, failures.
#include "solvers/sliding_window_ba.h"

#include <gtest/gtest.h>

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
    for (int k = 1; k < kFrames; ++k) {
      const PoseSolverResult f2f = solver.Solve(sequence.rig, CorrespondencesBetween(sequence, k - 1, k));
      ASSERT_TRUE(f2f.success) << f2f.failure_reason;
      const Eigen::Isometry3d prev_from_cur = f2f.cur_from_prev.inverse();
      chained.push_back(chained[k - 1] * prev_from_cur);
      // As a pipeline would: chain the new frame onto the refined previous one, then refine the window.
      windowed.push_back(windowed[k - 1] * prev_from_cur);
      const int first = std::max(0, k - options.window_size + 1);
      const SlidingWindowResult result = ba.Refine(sequence.rig, Window(sequence, windowed, first, k));
      ASSERT_TRUE(result.success) << result.failure_reason;
      EXPECT_LE(result.final_cost, result.initial_cost);
      for (int j = first; j <= k; ++j) windowed[j] = result.world_from_cam[j - first];
    }
    const double f2f_error = MeanPositionError(chained, sequence.world_from_cam);
    const double ba_error = MeanPositionError(windowed, sequence.world_from_cam);
    std::printf("seed %d: mean position error frame-to-frame %.4f m, window BA %.4f m, ratio %.3f\n",
                static_cast<int>(seed), f2f_error, ba_error, ba_error / f2f_error);
    // Measured ratios 0.587, 0.270, 0.373 (mean 0.410) with CeresRansac's defaults (points held fixed).
    EXPECT_LT(ba_error / f2f_error, 0.75);
    sum_ratio += ba_error / f2f_error;
  }
  EXPECT_LT(sum_ratio / 3.0, 0.55);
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
