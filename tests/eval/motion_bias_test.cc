// MotionBiasAccumulator on exact synthetic correspondences: zero bias when there is none, and the planted depth
// scale or disparity offset recovered when there is one.
#include "cforb/eval/motion_bias.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <optional>

#include "cforb/eval/frontend_bias.h"
#include "cforb/synth/synthetic_sequence.h"
#include "tests/solvers/synthetic_stereo.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

using testing::KittiLikeCurFromPrev;
using testing::MakeSyntheticProblem;
using testing::SyntheticOptions;
using testing::SyntheticProblem;

constexpr int kWidth = static_cast<int>(testing::kImageWidth);

SyntheticProblem Problem(double noise_px, uint64_t seed = 7, int num_points = 400) {
  SyntheticOptions options;
  options.num_points = num_points;
  options.noise_px = noise_px;
  options.min_depth_m = 5.0;
  options.max_depth_m = 80.0;
  options.seed = seed;
  return MakeSyntheticProblem(options);
}

// Moves every previous right observation by +shift px (the disparity shrinks by shift) and re-triangulates, as a
// matcher with that bias would; the current right observation gets the same shift.
void ShiftRightObservations(const StereoRig& rig, double shift, Correspondences* correspondences) {
  for (StereoCorrespondence& c : *correspondences) {
    c.right_in_prev.x() += shift;
    c.right_in_cur.x() += shift;
    const double z = rig.f * rig.baseline / (c.left_in_prev.x() - c.right_in_prev.x());
    c.point_in_prev = {(c.left_in_prev.x() - rig.cu) * z / rig.f, (c.left_in_prev.y() - rig.cv) * z / rig.f, z};
  }
}

// `true_cur_from_prev` defaults to the motion the problem's correspondences were made with.
MotionBiasReport Measure(const SyntheticProblem& problem,
                         const std::optional<Eigen::Isometry3d>& true_cur_from_prev = std::nullopt) {
  MotionBiasAccumulator accumulator(MotionBiasOptions(), problem.rig, kWidth);
  accumulator.Add(problem.correspondences, true_cur_from_prev.value_or(problem.cur_from_prev));
  return accumulator.Report();
}

TEST(MotionBias, ExactDataHasNoBias) {
  const MotionBiasReport report = Measure(Problem(0.0));
  EXPECT_EQ(report.frames, 1);
  EXPECT_EQ(report.outliers, 0);
  EXPECT_GT(report.all.count, 300);
  EXPECT_NEAR(report.all.mean_u, 0.0, 1e-6);
  EXPECT_NEAR(report.all.mean_disparity, 0.0, 1e-6);
  EXPECT_NEAR(report.all.depth_scale, 1.0, 1e-6);
  EXPECT_NEAR(report.all.disparity_offset, 0.0, 1e-5);
}

TEST(MotionBias, RecoversAPlantedDisparityOffset) {
  SyntheticProblem problem = Problem(0.0);
  ShiftRightObservations(problem.rig, 0.2, &problem.correspondences);  // disparities 0.2 px too small
  const MotionBiasReport report = Measure(problem);
  // The fit is one linearised step: exact to first order in the 0.2 px over disparities of 7-150 px.
  EXPECT_NEAR(report.all.disparity_offset, 0.2, 0.01);
  EXPECT_LT(report.all.depth_scale, 0.999);  // points triangulated too far away
  EXPECT_LT(report.all.mean_outward, 0.0);   // they are predicted to move outwards too little
  // A constant offset is a larger depth error for far points: the scale falls with disparity.
  EXPECT_LT(report.by_disparity[2].depth_scale, report.by_disparity[4].depth_scale);
}

TEST(MotionBias, RecoversAPlantedDepthScale) {
  SyntheticProblem problem = Problem(0.0);
  for (StereoCorrespondence& c : problem.correspondences) c.point_in_prev *= 1.02;
  const MotionBiasReport report = Measure(problem);
  EXPECT_NEAR(report.all.depth_scale, 1.0 / 1.02, 2e-4);
  for (const ResidualStats& bin : report.by_disparity) {
    if (bin.count > 20) EXPECT_NEAR(bin.depth_scale, 1.0 / 1.02, 5e-4);
  }
}

TEST(MotionBias, NoisyDataStaysUnbiased) {
  // 0.5 px on every coordinate of both frames, as the solver tests use, 2,000 points. Measured over these 20
  // seeds: |scale - 1| <= 0.0032 (mean 1.0013: the noise in the triangulated depth itself), |offset| <= 0.046 px
  // (mean -0.007). KITTI 06 gives 0.975 below 5 px of disparity (docs/bias.md), far outside this.
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const MotionBiasReport report = Measure(Problem(0.5, seed, 2000));
    EXPECT_NEAR(report.all.depth_scale, 1.0, 0.005) << "seed " << seed;
    EXPECT_NEAR(report.all.disparity_offset, 0.0, 0.07) << "seed " << seed;
  }
}

TEST(MotionBias, CountsOutliersApart) {
  SyntheticProblem problem = Problem(0.0);
  for (int i = 0; i < 10; ++i) problem.correspondences[i].left_in_cur.x() += 20.0;
  const MotionBiasReport report = Measure(problem);
  EXPECT_EQ(report.outliers, 10);
  EXPECT_NEAR(report.all.depth_scale, 1.0, 1e-6);
}

// A roll left out of the "true" motion is what the influence's step must put back, all of it in roll, and the
// cells must add up to the step.
TEST(MotionBias, MotionInfluenceRecoversAPlantedRoll) {
  const SyntheticProblem problem = Problem(0.0);
  constexpr double kRollMdeg = 10.0;
  const double roll_rad = kRollMdeg / 1000.0 * M_PI / 180.0;
  const Eigen::Isometry3d missing_roll(Eigen::AngleAxisd(-roll_rad, Eigen::Vector3d::UnitZ()));
  MotionBiasAccumulator accumulator(MotionBiasOptions(), problem.rig, kWidth, static_cast<int>(testing::kImageHeight));
  accumulator.Add(problem.correspondences, missing_roll * problem.cur_from_prev);
  const MotionInfluence influence = accumulator.Report().influence;
  ASSERT_EQ(influence.cells.size(), 12u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double matches = 0.0;
  for (size_t i = 0; i < influence.cells.size(); ++i) {
    sum += influence.cells[i];
    matches += influence.matches_per_frame[i];
  }
  std::printf("[motion_bias] planted roll %.1f mdeg: step %.4f %.4f %.4f mdeg over %.0f matches\n", kRollMdeg,
              influence.total.x(), influence.total.y(), influence.total.z(), matches);
  EXPECT_NEAR(influence.total.z(), kRollMdeg, 0.01);  // measured 10.0000
  EXPECT_NEAR(influence.total.x(), 0.0, 0.01);
  EXPECT_NEAR(influence.total.y(), 0.0, 0.01);
  EXPECT_NEAR((sum - influence.total).norm(), 0.0, 1e-9);
  EXPECT_GT(matches, 300.0);
}

// A "true" motion that moved the camera 5 mm less to the right and 3 mm less far down than the data did: the step
// puts the translation back, in the camera's prev_from_cur as scripts/frame_errors.py reports it, and adds no
// rotation. (Not a forward error: the disparity offset fitted at the given motion, which the step applies as the
// tracker would, takes up part of one, as a depth scale and a forward motion trade off.)
TEST(MotionBias, MotionInfluenceRecoversAPlantedTranslation) {
  const SyntheticProblem problem = Problem(0.0);
  const Eigen::Vector3d missing_mm(5.0, 3.0, 0.0);
  Eigen::Isometry3d short_prev_from_cur = problem.cur_from_prev.inverse();
  short_prev_from_cur.translation() -= missing_mm / 1000.0;
  const MotionBiasReport report = Measure(problem, short_prev_from_cur.inverse());
  const MotionInfluence& influence = report.influence;
  std::printf("[motion_bias] planted translation (5, 3, 0) mm: step %.4f %.4f %.4f mm, rotation %.4f %.4f %.4f mdeg, "
              "offset %.4f px\n", influence.translation_mm.x(), influence.translation_mm.y(),
              influence.translation_mm.z(), influence.total.x(), influence.total.y(), influence.total.z(),
              influence.disparity_offset);
  EXPECT_NEAR(influence.translation_mm.x(), missing_mm.x(), 0.01);  // measured 4.9984
  EXPECT_NEAR(influence.translation_mm.y(), missing_mm.y(), 0.01);  // measured 2.9978
  EXPECT_NEAR(influence.translation_mm.z(), 0.0, 0.5);              // measured -0.26, with the fitted offset
  EXPECT_NEAR(influence.total.norm(), 0.0, 0.05);                   // measured 0.034 mdeg
}

TEST(MotionBias, MotionInfluenceOfExactDataIsZero) {
  const MotionInfluence influence = Measure(Problem(0.0)).influence;
  EXPECT_EQ(influence.rows, 1);  // no image height given
  EXPECT_NEAR(influence.total.norm(), 0.0, 1e-6);
  EXPECT_NEAR(influence.translation_mm.norm(), 0.0, 1e-6);
}

TEST(MotionBias, MarkdownHasEveryBin) {
  const std::string md = Measure(Problem(0.0)).Markdown();
  EXPECT_NE(md.find("| [1, 5) |"), std::string::npos);
  EXPECT_NE(md.find("| 4 of 4 |"), std::string::npos);
  EXPECT_NE(md.find("| [60, 150) right |"), std::string::npos);
  EXPECT_NE(md.find("| roll | 1 of 4 |"), std::string::npos);
}

TEST(MotionBias, RejectsBadOptions) {
  MotionBiasOptions options;
  options.disparity_edges = {5};
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = MotionBiasOptions();
  options.outlier_px = 0.0;
  EXPECT_THROW(MotionBiasAccumulator(options, testing::KittiRig(), kWidth), std::invalid_argument);
}

// The roll and the translation of docs/bias.md: from frame 12 (before it the ground truth is extrapolated), the
// step from the true motion with the capped detector of before (orb_features = 3000) against the default one.
TEST(MotionBiasKitti, Gray06StepFromTheTrueMotion) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const auto sequence = OpenKittiSequence(root + "/kitti", "06", KittiCamera::kGray);
  MotionBiasOptions options;
  options.first_frame = 13;
  options.column_bins = 6;
  FrontendOptions capped;
  capped.extractor.orb_features = 3000;
  const MotionInfluence before = MeasureFrontendBias(*sequence, capped, options).influence;
  const MotionInfluence after = MeasureFrontendBias(*sequence, FrontendOptions(), options).influence;
  std::printf("[motion_bias] KITTI 06 roll step, capped %.2f, uncapped %.2f mdeg per frame pair\n", before.total.z(),
              after.total.z());
  // Measured -8.79 and -4.21 with FREAK's integer boxes (-7.80 and -3.55 with the sub-pixel boxes of before; the
  // trackers' own roll errors then: -9.15 and -4.60, scripts/frame_errors.py).
  EXPECT_LT(before.total.z(), -6.5);
  EXPECT_GT(after.total.z(), -4.5);
  // The sideways and vertical translation the matches pull towards at the true motion, either detector: the
  // per-frame translation error that every CFORB config shares (docs/bias.md, "What the rest of t_err is").
  // Measured (-5.83, 3.15) capped and (-5.28, 3.68) mm uncapped (sub-pixel FREAK boxes: (-5.63, 3.06), (-5.03, 3.70)).
  std::printf("[motion_bias] KITTI 06 translation step, uncapped %.2f %.2f %.2f mm per frame pair\n",
              after.translation_mm.x(), after.translation_mm.y(), after.translation_mm.z());
  for (const MotionInfluence* influence : {&before, &after}) {
    EXPECT_LT(influence->translation_mm.x(), -4.0);
    EXPECT_GT(influence->translation_mm.y(), 2.5);
  }
}

TEST(MotionBiasKitti, Gray06ShowsTheDisparityOffset) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const auto sequence = OpenKittiSequence(root + "/kitti", "06", KittiCamera::kGray);
  const MotionBiasReport report = MeasureFrontendBias(*sequence, FrontendOptions(), MotionBiasOptions());
  // Measured (docs/bias.md): 11,981 matches, offset 0.203 px, depth scale 0.9753 below 5 px of disparity.
  EXPECT_GT(report.all.count, 10000);
  EXPECT_GT(report.all.disparity_offset, 0.14);
  EXPECT_LT(report.all.disparity_offset, 0.27);
  EXPECT_LT(report.by_disparity[0].depth_scale, 0.985);
}

TEST(MotionBiasSynthetic, StreetHasNoBias) {
  SynthOptions synth;
  synth.frames = 30;
  synth.seed = 2;
  const MotionBiasReport report =
      MeasureFrontendBias(*MakeSyntheticSequence(synth), FrontendOptions(), MotionBiasOptions());
  std::printf("[motion_bias] synthetic street: %d matches, offset %.4f px, depth scale %.5f\n", report.all.count,
              report.all.disparity_offset, report.all.depth_scale);
  EXPECT_GT(report.all.count, 5000);
  // Measured: 14,941 matches, offset -0.005 px, depth scale 1.00011.
  EXPECT_LT(std::abs(report.all.disparity_offset), 0.04);
  EXPECT_NEAR(report.all.depth_scale, 1.0, 0.002);
}

}  // namespace
}  // namespace cforb
