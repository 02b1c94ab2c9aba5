// The KITTI metric against values derived by hand: exact on hand-built trajectories, and on the full official
// ground truth with known errors (1 % scale, constant yaw rate, position noise).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "cforb/eval/kitti_metric.h"
#include "cforb/eval/plots.h"
#include "cforb/eval/report.h"
#include "cforb/io/error.h"
#include "tests/eval/straight_line.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

using ::cforb::testing::StraightLine;

constexpr double kRadToDeg = 180.0 / M_PI;

KittiMetricOptions ShortOptions(int step) {
  KittiMetricOptions options;
  options.lengths = {5, 10};
  options.step = step;
  return options;
}

TEST(LastFrame, FirstFrameStrictlyBeyondTheLength) {
  const std::vector<double> distances = TrajectoryDistances(StraightLine(31, 1.0));
  EXPECT_EQ(distances[30], 30.0);
  EXPECT_EQ(LastFrameFromSegmentLength(distances, 0, 5.0), 6);  // 5 m is not > 5 m; 6 m is
  EXPECT_EQ(LastFrameFromSegmentLength(distances, 24, 5.0), 30);
  EXPECT_EQ(LastFrameFromSegmentLength(distances, 25, 5.0), -1);  // would need 31 m
  EXPECT_EQ(LastFrameFromSegmentLength(distances, 3, 4.5), 8);
}

// Ground truth: 31 poses 1 m apart along z. Estimate: 2 m apart. A segment of length L starting at f ends at
// l = f + L + 1, so |t_E| = (l - f) = L + 1 and t_err = (L + 1) / L: 120 % for L = 5, 110 % for L = 10.
TEST(KittiMetric, StraightLineSegmentsByHand) {
  const Trajectory gt = StraightLine(31, 1.0);
  const Trajectory est = StraightLine(31, 2.0);
  const SequenceEvaluation sequence = EvaluateSequence("line", gt, est, ShortOptions(1));
  // L = 5: f in 0..24 (25 segments); L = 10: f in 0..19 (20 segments).
  ASSERT_EQ(sequence.segments.size(), 45u);
  for (const SegmentError& s : sequence.segments) {
    EXPECT_EQ(s.last_frame, s.first_frame + static_cast<int>(s.length_m) + 1);
    EXPECT_NEAR(s.t_err_per_m, (s.length_m + 1.0) / s.length_m, 1e-14);
    EXPECT_EQ(s.r_err_rad_per_m, 0.0);
    // Devkit speed = L / (0.1 s * (l - f + 1)) = L / (0.1 * (L + 2)).
    EXPECT_NEAR(s.speed_m_per_s, s.length_m / (0.1 * (s.length_m + 2.0)), 1e-12);
  }
  const KittiEvaluation e = PoolEvaluations({sequence});
  EXPECT_EQ(e.segments, 45);
  EXPECT_NEAR(e.t_err_percent, 100.0 * (25 * 1.2 + 20 * 1.1) / 45, 1e-11);  // 115.556 %
  EXPECT_EQ(e.r_err_deg_per_m, 0.0);
  ASSERT_EQ(e.per_length.size(), 2u);
  EXPECT_EQ(e.per_length[0].segments, 25);
  EXPECT_NEAR(e.per_length[0].t_err_percent, 120.0, 1e-11);
  EXPECT_EQ(e.per_length[1].segments, 20);
  EXPECT_NEAR(e.per_length[1].t_err_percent, 110.0, 1e-11);
  // Speeds 7.14 m/s (L = 5) and 8.33 m/s (L = 10) fall in the devkit's overlapping +-2 m/s bins: 6 holds only the
  // first, 8 both, 10 only the second.
  ASSERT_EQ(e.per_speed.size(), 3u);
  EXPECT_EQ(e.per_speed[0].key, 6.0);
  EXPECT_EQ(e.per_speed[0].segments, 25);
  EXPECT_EQ(e.per_speed[1].key, 8.0);
  EXPECT_EQ(e.per_speed[1].segments, 45);
  EXPECT_EQ(e.per_speed[2].key, 10.0);
  EXPECT_EQ(e.per_speed[2].segments, 20);
  // Position error at frame i is i metres: ATE = sqrt(sum i^2 / 31) = sqrt(30 * 61 / 6) = sqrt(305).
  EXPECT_NEAR(e.ate_rmse_m, std::sqrt(305.0), 1e-12);
  EXPECT_EQ(e.end_drift_m, 30.0);
  EXPECT_EQ(e.end_drift_percent, 100.0);
}

TEST(KittiMetric, StepSkipsStartFrames) {
  const SequenceEvaluation sequence =
      EvaluateSequence("line", StraightLine(31, 1.0), StraightLine(31, 1.0), ShortOptions(2));
  // Even starts only: L = 5 at f = 0, 2, ..., 24 (13); L = 10 at f = 0, 2, ..., 18 (10).
  EXPECT_EQ(sequence.segments.size(), 23u);
  for (const SegmentError& s : sequence.segments) EXPECT_EQ(s.first_frame % 2, 0);
  EXPECT_EQ(PoolEvaluations({sequence}).t_err_percent, 0.0);
}

TEST(KittiMetric, TooShortForAnySegmentIsUndefinedNotZero) {
  const KittiEvaluation e = PoolEvaluations({EvaluateSequence("s", StraightLine(5, 1.0), StraightLine(5, 1.0), {})});
  EXPECT_EQ(e.segments, 0);
  EXPECT_TRUE(std::isnan(e.t_err_percent));
  const std::string json = FormatEvaluationJson(e);
  EXPECT_NE(json.find("\"t_err_percent\":null"), std::string::npos) << json;
  EXPECT_NE(FormatEvaluationTable(e).find("n/a"), std::string::npos);
}

TEST(KittiMetric, PoseCountMismatchAndBadOptions) {
  try {
    EvaluateSequence("07", StraightLine(10, 1.0), StraightLine(9, 1.0), ShortOptions(1));
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "sequence 07: the estimate has 9 poses but the ground truth has 10");
  }
  KittiMetricOptions options;
  options.lengths = {};
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.lengths = {5, -1};
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.lengths = {5};
  options.step = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options.step = 1;
  EXPECT_NO_THROW(options.Check());
  EXPECT_EQ(ParseLengthList("5,10,20.5"), (std::vector<double>{5, 10, 20.5}));
  for (const char* bad : {"", "5,", ",5", "5,x", "0", "-5", "5,,10", "nan", "inf"}) {
    EXPECT_THROW(ParseLengthList(bad), std::invalid_argument) << bad;
  }
}

TEST(KittiMetric, FilePoseCountMismatchNamesTheEstimate) {
  const std::string dir = testing::MakeTempDir("eval");
  WriteKittiTrajectory(dir + "/gt.txt", StraightLine(10, 1.0));
  WriteKittiTrajectory(dir + "/est.txt", StraightLine(9, 1.0));
  try {
    EvaluateKittiFiles("x", dir + "/gt.txt", dir + "/est.txt", ShortOptions(1));
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir + "/est.txt: has 9 poses but the ground truth " + dir + "/gt.txt has 10");
  }
}

// ---- Full official ground truth (../shared/data/kitti_gt/poses) ----

Trajectory ReadGt(const std::string& root, const std::string& name) {
  return ReadKittiTrajectory(root + "/kitti_gt/poses/" + name + ".txt");
}

// The segment frames must follow the devkit rule on the real distances: l is the first frame beyond d[f] + L.
void ExpectDevkitLastFrames(const Trajectory& gt, const SequenceEvaluation& sequence) {
  const std::vector<double> d = TrajectoryDistances(gt);
  for (const SegmentError& s : sequence.segments) {
    ASSERT_GT(d[s.last_frame], d[s.first_frame] + s.length_m);
    ASSERT_LE(d[s.last_frame - 1], d[s.first_frame] + s.length_m);
    ASSERT_EQ(s.first_frame % 10, 0);
  }
}

TEST(KittiMetricOnRealGroundTruth, GroundTruthAgainstItselfIsZero) {
  CFORB_DATA_ROOT_OR_SKIP(data);
  std::vector<SequenceEvaluation> sequences;
  for (int i = 0; i <= 10; ++i) {
    char name[8];
    std::snprintf(name, sizeof(name), "%02d", i);
    const Trajectory gt = ReadGt(data, name);
    sequences.push_back(EvaluateSequence(name, gt, gt, KittiMetricOptions()));
  }
  EXPECT_EQ(sequences[0].num_poses, 4541);
  EXPECT_EQ(sequences[0].segments.size(), 3283u);  // measured; every segment checked in the other tests
  const KittiEvaluation e = PoolEvaluations(std::move(sequences));
  EXPECT_GT(e.segments, 10000);
  // Not exactly 0: acos(1 - eps) ~ 1e-8 rad for an identity computed in floating point.
  EXPECT_LT(e.t_err_percent, 1e-10);
  EXPECT_LT(e.r_err_deg_per_m, 1e-7);
  EXPECT_EQ(e.ate_rmse_m, 0.0);
  EXPECT_EQ(e.end_drift_m, 0.0);
}

// Translations scaled by 1.01: E = [I | -0.01 * R_l^-1 (t_l - t_f)], so r = 0 and t_err = 1 % of the segment's chord
// |t_l - t_f| over its length: slightly under 1 % because a curved path is longer than its chord.
TEST(KittiMetricOnRealGroundTruth, OnePercentScaleError) {
  CFORB_DATA_ROOT_OR_SKIP(data);
  const Trajectory gt = ReadGt(data, "00");
  Trajectory est = gt;
  for (auto& pose : est) pose.translation() *= 1.01;
  const SequenceEvaluation sequence = EvaluateSequence("00", gt, est, KittiMetricOptions());
  ExpectDevkitLastFrames(gt, sequence);
  double expected_sum = 0.0;
  for (const SegmentError& s : sequence.segments) {
    const double chord = (gt[s.last_frame].translation() - gt[s.first_frame].translation()).norm();
    expected_sum += 0.01 * chord / s.length_m;
    // KITTI rotations are orthonormal to ~1e-6 only, hence the relative tolerance.
    ASSERT_NEAR(s.t_err_per_m, 0.01 * chord / s.length_m, 1e-5 * 0.01) << s.first_frame << " " << s.length_m;
    ASSERT_LT(s.r_err_rad_per_m, 1e-9);
  }
  const KittiEvaluation e = PoolEvaluations({sequence});
  EXPECT_NEAR(e.t_err_percent, 100.0 * expected_sum / sequence.segments.size(), 1e-8);
  // Measured 0.6166 % on 00 (its 800 m segments turn a lot, so chords are much shorter than paths; the straight
  // highway 01 gives 0.956 %, cforb_eval on a scaled copy).
  EXPECT_NEAR(e.t_err_percent, 0.6166, 0.0005);
  EXPECT_LT(e.r_err_deg_per_m, 1e-7);
  // ATE: |0.01 t_i| at every frame.
  double squared = 0.0;
  for (const auto& pose : gt) squared += (0.01 * pose.translation()).squaredNorm();
  EXPECT_NEAR(e.ate_rmse_m, std::sqrt(squared / gt.size()), 1e-9);
  EXPECT_NEAR(e.end_drift_m, 0.01 * gt.back().translation().norm(), 1e-12);
}

// est_i = [Ry(w i) R_i | t_i]: R_E = R_l^-1 Ry(-w (l - f)) R_l, a rotation by exactly w (l - f), so
// r_err = w (l - f) / L for every segment.
TEST(KittiMetricOnRealGroundTruth, ConstantYawRate) {
  CFORB_DATA_ROOT_OR_SKIP(data);
  const double w = 1e-4;  // rad per frame
  const Trajectory gt = ReadGt(data, "05");
  Trajectory est = gt;
  for (size_t i = 0; i < est.size(); ++i) {
    est[i].linear() = Eigen::AngleAxisd(w * i, Eigen::Vector3d::UnitY()).toRotationMatrix() * gt[i].linear();
  }
  const SequenceEvaluation sequence = EvaluateSequence("05", gt, est, KittiMetricOptions());
  ExpectDevkitLastFrames(gt, sequence);
  double expected_sum = 0.0;
  for (const SegmentError& s : sequence.segments) {
    const double expected = w * (s.last_frame - s.first_frame) / s.length_m;
    expected_sum += expected;
    ASSERT_NEAR(s.r_err_rad_per_m, expected, 1e-3 * expected) << s.first_frame << " " << s.length_m;
  }
  const KittiEvaluation e = PoolEvaluations({sequence});
  EXPECT_NEAR(e.r_err_deg_per_m, kRadToDeg * expected_sum / sequence.segments.size(), 1e-6);
  // 05 moves ~0.8 m per frame: measured 0.007304 deg/m (also cforb_eval on such a copy of 05.txt).
  EXPECT_NEAR(e.r_err_deg_per_m, 0.007304, 0.000001);
}

// p_est = p_gt + n with n ~ N(0, s^2 I): E = [I | -R^-1 (n_l - n_f)], so t_err = |n_l - n_f| / L exactly, and its
// mean is sqrt(2) s times the mean of a chi(3) variable, 2 sqrt(2 / pi): 4 s / sqrt(pi) ~ 2.257 s, divided by L.
TEST(KittiMetricOnRealGroundTruth, PositionNoiseIsBounded) {
  CFORB_DATA_ROOT_OR_SKIP(data);
  const double sigma = 0.05;
  const Trajectory gt = ReadGt(data, "00");
  Trajectory est = gt;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector3d> n;
  for (auto& pose : est) {
    n.emplace_back(noise(rng), noise(rng), noise(rng));
    pose.translation() += n.back();
  }
  const SequenceEvaluation sequence = EvaluateSequence("00", gt, est, KittiMetricOptions());
  double inverse_length_sum = 0.0;
  for (const SegmentError& s : sequence.segments) {
    ASSERT_NEAR(s.t_err_per_m, (n[s.last_frame] - n[s.first_frame]).norm() / s.length_m, 1e-9);
    ASSERT_LT(s.r_err_rad_per_m, 1e-9);
    inverse_length_sum += 1.0 / s.length_m;
  }
  const KittiEvaluation e = PoolEvaluations({sequence});
  const double expected_percent = 100.0 * sigma * 4.0 / std::sqrt(M_PI) * inverse_length_sum / e.segments;
  // Measured on seed 42: t_err 0.039914 % against 0.039726 % expected (+0.5 %), ATE 1.0028 x sigma sqrt(3).
  EXPECT_NEAR(e.t_err_percent, expected_percent, 0.02 * expected_percent);
  EXPECT_NEAR(e.ate_rmse_m, sigma * std::sqrt(3.0), 0.02 * sigma * std::sqrt(3.0));
}

TEST(KittiMetricOnRealGroundTruth, PoolingWeightsEverySegmentEqually) {
  CFORB_DATA_ROOT_OR_SKIP(data);
  const Trajectory gt00 = ReadGt(data, "00");
  const Trajectory gt05 = ReadGt(data, "05");
  Trajectory est00 = gt00;
  for (auto& pose : est00) pose.translation() *= 1.01;
  const SequenceEvaluation scaled = EvaluateSequence("00", gt00, est00, KittiMetricOptions());
  const SequenceEvaluation exact = EvaluateSequence("05", gt05, gt05, KittiMetricOptions());
  const double scaled_t = PoolEvaluations({scaled}).t_err_percent;
  const KittiEvaluation e = PoolEvaluations({scaled, exact});
  EXPECT_EQ(e.segments, static_cast<int>(scaled.segments.size() + exact.segments.size()));
  EXPECT_NEAR(e.t_err_percent, scaled_t * scaled.segments.size() / e.segments, 1e-9);
  EXPECT_NEAR(e.end_drift_percent, 100.0 * scaled.end_drift_m / (scaled.path_length_m + exact.path_length_m), 1e-9);
  const std::string json = FormatEvaluationJson(e);
  for (const char* key : {"\"t_err_percent\":", "\"r_err_deg_per_m\":", "\"segments\":", "\"ate_rmse_m\":",
                          "\"end_drift_m\":", "\"end_drift_percent\":", "\"name\":\"05\"", "\"per_length\":",
                          "\"per_speed\":"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
  EXPECT_EQ(json.find('\n'), std::string::npos);
}

TEST(Plots, WritesPngsOrSaysWhyNot) {
  const std::string dir = testing::MakeTempDir("plots");
  const KittiEvaluation e =
      PoolEvaluations({EvaluateSequence("line", StraightLine(31, 1.0), StraightLine(31, 2.0), ShortOptions(1))});
  const PlotResult result = WriteEvaluationPlots(e, dir + "/out");
  if (std::system("command -v gnuplot >/dev/null 2>&1") == 0) {
    ASSERT_TRUE(result.plotted) << result.message;
    EXPECT_EQ(result.images.size(), 5u);  // path + tl, rl, ts, rs
    for (const auto& png : result.images) EXPECT_GT(std::filesystem::file_size(png), 1000u) << png;
  }
  // Without gnuplot on PATH the evaluation stands and the reason is one line.
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  setenv("PATH", "/nonexistent", 1);
  const PlotResult skipped = WriteEvaluationPlots(e, dir + "/skipped");
  setenv("PATH", path.c_str(), 1);
  EXPECT_FALSE(skipped.plotted);
  EXPECT_EQ(skipped.message, "gnuplot not found: plots skipped");
  EXPECT_THROW(WriteEvaluationPlots(e, "/proc/cforb_cannot_create"), InputError);
}

}  // namespace
}  // namespace cforb
