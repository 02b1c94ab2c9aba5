// StereoOdometry end to end in-process: accuracy on the shared KITTI 06 clip and on a synthetic street sequence,
// lost-frame handling (a black frame, an unreadable frame), determinism, option checks. Bounds were measured on
// this code (commands and numbers in docs/results.md), with a margin for compiler/library differences.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cforb/eval/kitti_metric.h"
#include "cforb/io/stereo_sequence.h"
#include "cforb/odometry/stereo_odometry.h"
#include "cforb/synth/synthetic_world.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

struct OdometryRun {
  Trajectory estimate;
  std::vector<OdometryStats> stats;
};

// The clip's frames, decoded once for all tests of this file (51 pairs, ~46 MB).
struct KittiClip {
  StereoRig rig;
  std::vector<StereoFrame> frames;
  Trajectory truth;
};

KittiClip LoadClip(const std::string& root, const std::string& sequence_name, KittiCamera camera) {
  KittiClip c;
  const auto sequence = OpenKittiSequence(root, sequence_name, camera);
  c.rig = sequence->Calibration().rig;
  for (int i = 0; i < sequence->NumFrames(); ++i) c.frames.push_back(sequence->LoadFrame(i));
  c.truth = *sequence->GroundTruth();
  return c;
}

const KittiClip& Kitti06(const std::string& root) {
  static const KittiClip clip = LoadClip(root + "/kitti", "06", KittiCamera::kGray);
  return clip;
}

// Summed length of the steps between consecutive positions.
double PathLength(const Trajectory& poses) {
  double length = 0.0;
  for (size_t i = 1; i < poses.size(); ++i) length += (poses[i].translation() - poses[i - 1].translation()).norm();
  return length;
}

// `black` frames get all-zero images (a capped or dropped camera).
OdometryRun Track(const StereoOdometryOptions& options, const KittiClip& clip, int frames, int black = -1) {
  StereoOdometry odometry(options, clip.rig);
  OdometryRun run;
  for (int i = 0; i < frames; ++i) {
    const StereoFrame& f = clip.frames[i];
    TrackResult tracked;
    if (i == black) {
      tracked = odometry.Track(cv::Mat::zeros(f.left.size(), CV_8UC1), cv::Mat::zeros(f.right.size(), CV_8UC1),
                               f.timestamp);
    } else {
      tracked = odometry.Track(f.left, f.right, f.timestamp);
    }
    run.estimate.push_back(tracked.world_from_cam);
    run.stats.push_back(tracked.stats);
  }
  return run;
}

int LostCount(const OdometryRun& run) {
  int lost = 0;
  for (const OdometryStats& s : run.stats) lost += s.lost ? 1 : 0;
  return lost;
}

void ExpectFinite(const OdometryRun& run) {
  for (size_t i = 0; i < run.estimate.size(); ++i) {
    EXPECT_TRUE(run.estimate[i].matrix().allFinite()) << "frame " << i;
  }
}

KittiEvaluation Evaluate(const Trajectory& estimate, const Trajectory& truth, const std::vector<double>& lengths) {
  KittiMetricOptions options;
  options.lengths = lengths;
  options.step = 1;
  return PoolEvaluations({EvaluateSequence("test", truth, estimate, options)});
}

// The devkit formula on the short segments issue 5 names for the 51-frame clip.
KittiEvaluation ShortSegments(const Trajectory& estimate, const Trajectory& truth) {
  return Evaluate(estimate, truth, {5, 10, 20, 30, 40});
}

StereoOdometryOptions Options(SolverKind solver, int window) {
  StereoOdometryOptions options;
  options.solver = solver;
  options.window_size = window;
  return options;
}

void ExpectAccuracy(const char* name, const StereoOdometryOptions& options, double max_t_percent,
                    double max_r_deg_per_m) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const KittiClip& clip = Kitti06(root);
  const OdometryRun run = Track(options, clip, static_cast<int>(clip.frames.size()));
  ExpectFinite(run);
  EXPECT_EQ(LostCount(run), 0);
  const KittiEvaluation eval = ShortSegments(run.estimate, clip.truth);
  std::printf("[stereo_odometry] KITTI 06 f0-50 %s: t_err %.3f %%  r_err %.4f deg/m  (%d segments)\n", name,
              eval.t_err_percent, eval.r_err_deg_per_m, eval.segments);
  EXPECT_GT(eval.segments, 100);
  EXPECT_LT(eval.t_err_percent, max_t_percent);
  EXPECT_LT(eval.r_err_deg_per_m, max_r_deg_per_m);
}

// Measured with the disparity offset self-calibrated and the detector uncapped (docs/bias.md); before both:
// 1.236 / 1.305 / 1.176 %, with the offset only 0.748 / 0.797 / 0.719 % and 0.0200 / 0.0199 / 0.0178 deg/m.
TEST(StereoOdometryKitti, CeresFrameToFrameAccuracy) {
  // Measured 0.749 % / 0.0172 deg/m (0.748 with Ceres' default stop, 0.751 / 0.0170 before FREAK's integer boxes,
  // docs/results.md); issue 9's bars are 0.80 % and 0.018 deg/m.
  ExpectAccuracy("ceres", Options(SolverKind::kCeres, 0), 0.80, 0.018);
}

TEST(StereoOdometryKitti, GaussNewtonFrameToFrameAccuracy) {
  // Measured 0.770 % / 0.0168 deg/m (0.764 / 0.0171 before FREAK's integer boxes).
  ExpectAccuracy("gn", Options(SolverKind::kGaussNewton, 0), 0.82, 0.019);
}

TEST(StereoOdometryKitti, CeresWindowAccuracy) {
  // Measured 0.719 % / 0.0160 deg/m with the warm-started one-iteration window (issue 15) and the uncapped detector;
  // 0.717 % / 0.0160 with the cold 3-iteration window, 0.719 % / 0.0178 cold with 10 and the detector capped.
  // With FREAK's integer boxes (docs/results.md, "Speed, third round"): 0.717 % / 0.0162 deg/m.
  ExpectAccuracy("ceres+window5", Options(SolverKind::kCeres, 5), 0.76, 0.0175);
}

// The translation overestimate of issue 9 and its removal, on two camera pairs: estimated / true path length.
void ExpectPathRatio(const KittiClip& clip, const char* name, double offset_lo, double offset_hi, double ratio_lo,
                     double ratio_hi, double uncorrected_min) {
  const OdometryRun run = Track(StereoOdometryOptions(), clip, static_cast<int>(clip.frames.size()));
  EXPECT_EQ(LostCount(run), 0);
  const double ratio = PathLength(run.estimate) / PathLength(clip.truth);
  const double offset = run.stats.back().disparity_offset_px;
  StereoOdometryOptions trusting;
  trusting.disparity_offset.estimate = false;  // the calibration as given: the bias comes back
  const OdometryRun uncorrected = Track(trusting, clip, static_cast<int>(clip.frames.size()));
  const double uncorrected_ratio = PathLength(uncorrected.estimate) / PathLength(clip.truth);
  std::printf("[stereo_odometry] %s: path ratio %.4f (offset %.3f px), uncorrected %.4f\n", name, ratio, offset,
              uncorrected_ratio);
  EXPECT_GT(offset, offset_lo);
  EXPECT_LT(offset, offset_hi);
  EXPECT_GT(ratio, ratio_lo);
  EXPECT_LT(ratio, ratio_hi);
  EXPECT_GT(uncorrected_ratio, uncorrected_min);
}

TEST(StereoOdometryKitti, DisparityOffsetRemovesTheOverestimateOnGray06) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  // Measured: offset 0.266 px, ratio 1.0000; uncorrected 1.0073 (0.2815 / 0.9992 / 1.0089 before issue 15's third
  // round). Issue 9's bar is [0.997, 1.004].
  ExpectPathRatio(Kitti06(root), "KITTI 06 gray", 0.15, 0.35, 0.997, 1.004, 1.006);
}

TEST(StereoOdometryKitti, DisparityOffsetRemovesTheOverestimateOnColour04) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  // The colour pair of 04 (10 frames, 1.3 m per frame): measured offset 0.661 px, ratio 1.0044; uncorrected 1.0341
  // (0.682 / 1.0032 / 1.0340 before issue 15's third round).
  ExpectPathRatio(LoadClip(root + "/kitti_color", "04", KittiCamera::kColor), "KITTI 04 colour", 0.45, 0.85, 0.99,
                  1.01, 1.025);
}

TEST(StereoOdometryKitti, BlackFrameIsLostThenRecovers) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const KittiClip& clip = Kitti06(root);
  constexpr int kBlack = 10;
  const OdometryRun run = Track(StereoOdometryOptions(), clip, 21, kBlack);
  ExpectFinite(run);
  EXPECT_TRUE(run.stats[kBlack].lost);
  EXPECT_FALSE(run.stats[kBlack].lost_reason.empty());
  // The pair after the black one has nothing to match against (its predecessor had no features): lost as well.
  EXPECT_TRUE(run.stats[kBlack + 1].lost);
  for (int i = 1; i < 21; ++i) {
    if (i != kBlack && i != kBlack + 1) {
      EXPECT_FALSE(run.stats[i].lost) << "frame " << i;
    }
  }
  // Recovered: the motion measured after the gap (frames 11 to 20) is within 3 % of the truth.
  const Eigen::Isometry3d est = run.estimate[kBlack + 1].inverse() * run.estimate[20];
  const Eigen::Isometry3d gt = clip.truth[kBlack + 1].inverse() * clip.truth[20];
  const double path = (gt.translation()).norm();
  EXPECT_LT((est.translation() - gt.translation()).norm() / path, 0.03);
  // The two lost frames took the constant-velocity prediction: the position error they add stays small.
  EXPECT_LT((run.estimate[20].translation() - clip.truth[20].translation()).norm(), 0.6);
}

TEST(StereoOdometryKitti, UnreadableFrameIsSkippedAndNextFrameMeasured) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const KittiClip& clip = Kitti06(root);
  StereoOdometry odometry(StereoOdometryOptions(), clip.rig);
  OdometryRun run;
  for (int i = 0; i < 21; ++i) {
    const StereoFrame& f = clip.frames[i];
    const TrackResult tracked = i == 10 ? odometry.Skip(f.timestamp, "unreadable") : odometry.Track(f.left, f.right,
                                                                                                        f.timestamp);
    run.estimate.push_back(tracked.world_from_cam);
    run.stats.push_back(tracked.stats);
  }
  ExpectFinite(run);
  EXPECT_TRUE(run.stats[10].lost);
  EXPECT_EQ(run.stats[10].lost_reason, "unreadable");
  // Frame 11 is matched against frame 9 across the gap, so only the skipped frame is lost.
  EXPECT_EQ(LostCount(run), 1);
  EXPECT_LT((run.estimate[20].translation() - clip.truth[20].translation()).norm(), 0.6);
}

TEST(StereoOdometryKitti, TwoRunsGiveIdenticalPoses) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const KittiClip& clip = Kitti06(root);
  const StereoOdometryOptions options = Options(SolverKind::kCeres, 5);
  const OdometryRun a = Track(options, clip, 16);
  const OdometryRun b = Track(options, clip, 16);
  for (int i = 0; i < 16; ++i) {
    EXPECT_TRUE(a.estimate[i].matrix() == b.estimate[i].matrix()) << "frame " << i;
    EXPECT_EQ(a.stats[i].inliers, b.stats[i].inliers) << "frame " << i;
  }
}

TEST(StereoOdometrySynthetic, StreetSequenceAccuracy) {
  SynthOptions synth;
  synth.preset = SynthPreset::kStreet;
  synth.frames = 40;
  synth.seed = 3;
  const SyntheticWorld world(synth);
  StereoOdometry odometry(StereoOdometryOptions(), world.Calibration().rig);
  const std::vector<double> times = world.Timestamps();
  OdometryRun run;
  cv::Mat left, right;
  for (int i = 0; i < world.NumFrames(); ++i) {
    world.Render(i, &left, &right);
    const TrackResult tracked = odometry.Track(left, right, times[i]);
    run.estimate.push_back(tracked.world_from_cam);
    run.stats.push_back(tracked.stats);
  }
  ExpectFinite(run);
  EXPECT_EQ(LostCount(run), 0);
  const KittiEvaluation eval = Evaluate(run.estimate, world.GroundTruth(), {5, 10, 20});
  std::printf("[stereo_odometry] synthetic street 40 frames: t_err %.3f %%  r_err %.4f deg/m  (%d segments)\n",
              eval.t_err_percent, eval.r_err_deg_per_m, eval.segments);
  EXPECT_GT(eval.segments, 20);
  // Measured 0.067 % / 0.0017 deg/m.
  EXPECT_LT(eval.t_err_percent, 0.3);
  EXPECT_LT(eval.r_err_deg_per_m, 0.006);
  // The rendered images obey the calibration exactly: the estimate never passes its 3-sigma test, so the
  // calibration is kept as it is (the pooled estimate itself is 0.026 px here).
  for (const OdometryStats& s : run.stats) EXPECT_EQ(s.disparity_offset_px, 0.0) << "frame " << s.frame;
}

// The hard street of configs/synthetic_hard.flags, short: the right image rendered 0.5 px off the calibration (the
// kind of error docs/bias.md found on KITTI) and twice the noise. The frames are rendered once for both runs.
TEST(StereoOdometrySynthetic, HardStreetOffsetIsFoundAndRemoved) {
  SynthOptions synth;
  synth.frames = 60;
  synth.seed = 4;
  synth.noise_sigma = 2.0;
  synth.right_cu_offset_px = 0.5;
  const SyntheticWorld world(synth);
  KittiClip clip;
  clip.rig = world.Calibration().rig;
  clip.truth = world.GroundTruth();
  const std::vector<double> times = world.Timestamps();
  for (int i = 0; i < world.NumFrames(); ++i) {
    StereoFrame frame;
    frame.index = i;
    frame.timestamp = times[i];
    world.Render(i, &frame.left, &frame.right);
    clip.frames.push_back(std::move(frame));
  }
  // Measured: offset 0.489 px, ratio 1.0018; uncorrected 1.0189 (120 frames: 0.504 px, 1.0000, 1.0176).
  ExpectPathRatio(clip, "synthetic hard street", 0.42, 0.58, 0.997, 1.004, 1.012);
}

TEST(StereoOdometryOptions, CheckRejectsBadValues) {
  StereoOdometryOptions options;
  EXPECT_NO_THROW(options.Check());
  options.window_size = 1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.window_size = -3;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = StereoOdometryOptions();
  options.min_inliers = 2;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = StereoOdometryOptions();
  options.max_translation_m = 0.0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  StereoRig bad_rig;  // f = 0
  EXPECT_THROW(StereoOdometry(StereoOdometryOptions(), bad_rig), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
