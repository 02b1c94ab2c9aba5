// End to end: CFORB on the synthetic indoor sequence written UNRECTIFIED in the EuRoC layout (distorted, rotated
// raw cameras, rectified by the reader) stays within 10 % of its error on the same sequence written rectified.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cforb/eval/kitti_metric.h"
#include "cforb/io/raw_datasets.h"
#include "cforb/odometry/stereo_odometry.h"
#include "cforb/synth/euroc_layout.h"
#include "cforb/synth/synthetic_world.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

struct TrackedRun {
  double t_err_percent = 0.0;
  double r_err_deg_per_m = 0.0;
  int lost = 0;
};

TrackedRun TrackAndEvaluate(const StereoSequence& sequence) {
  StereoOdometry odometry(StereoOdometryOptions(), sequence.Calibration().rig);
  Trajectory estimate;
  TrackedRun run;
  for (int i = 0; i < sequence.NumFrames(); ++i) {
    const StereoFrame frame = sequence.LoadFrame(i);
    const TrackResult tracked = odometry.Track(frame.left, frame.right, frame.timestamp);
    estimate.push_back(tracked.world_from_cam);
    run.lost += tracked.stats.lost ? 1 : 0;
  }
  KittiMetricOptions metric;
  metric.lengths = {1, 2, 3};
  metric.step = 1;
  const KittiEvaluation eval = PoolEvaluations({EvaluateSequence(sequence.Name(), *sequence.GroundTruth(), estimate, metric)});
  run.t_err_percent = eval.t_err_percent;
  run.r_err_deg_per_m = eval.r_err_deg_per_m;
  return run;
}

TEST(EurocEndToEnd, UnrectifiedSequenceIsWithinTenPercentOfTheRectifiedOne) {
  SynthOptions options;
  options.preset = SynthPreset::kIndoor;
  options.frames = 20;
  const SyntheticWorld world(options);
  EurocLayoutOptions unrectified;
  EurocLayoutOptions rectified;
  rectified.unrectified = false;
  const std::string raw_root = testing::MakeTempDir("e2e_unrectified");
  const std::string rect_root = testing::MakeTempDir("e2e_rectified");
  WriteEurocLayout(world, raw_root, unrectified);
  WriteEurocLayout(world, rect_root, rectified);
  const TrackedRun raw = TrackAndEvaluate(*OpenEurocSequence(raw_root));
  const TrackedRun rect = TrackAndEvaluate(*OpenEurocSequence(rect_root));
  std::printf("t_err: unrectified %.4f %%, rectified %.4f %%; r_err %.5f / %.5f deg/m; lost %d / %d\n",
              raw.t_err_percent, rect.t_err_percent, raw.r_err_deg_per_m, rect.r_err_deg_per_m, raw.lost, rect.lost);
  EXPECT_EQ(raw.lost, 0);
  EXPECT_EQ(rect.lost, 0);
  EXPECT_LE(raw.t_err_percent, 1.10 * rect.t_err_percent);
  // Both must be real tracking, not two equally failed runs.
  EXPECT_LT(rect.t_err_percent, 2.0);
}

}  // namespace
}  // namespace cforb
