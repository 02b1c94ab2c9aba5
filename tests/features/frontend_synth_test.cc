// The frontend on the synthetic street (exact ground truth; issue 3, "Tests and figures"): circular matches are
// geometrically correct when the true relative motion reprojects their triangulated point within 2 px in both
// current images.
#include <algorithm>

#include <gtest/gtest.h>

#include "cforb/features/frontend.h"
#include "cforb/synth/synthetic_world.h"

namespace cforb {
namespace {

constexpr int kFrames = 6;

double GroundTruthError(const StereoRig& rig, const Eigen::Isometry3d& cur_from_prev, const StereoCorrespondence& c) {
  const Eigen::Vector3d p = cur_from_prev * c.point_in_prev;
  double left[2], right[2];
  ProjectStereo(rig, p.data(), left, right);
  return std::max((Eigen::Vector2d(left[0], left[1]) - c.left_in_cur).norm(),
                  (Eigen::Vector2d(right[0], right[1]) - c.right_in_cur).norm());
}

void RunStreet(bool predict) {
  SynthOptions synth;
  synth.preset = SynthPreset::kStreet;
  synth.frames = kFrames;
  synth.seed = 1;
  const SyntheticWorld world(synth);
  const StereoRig rig = world.Calibration().rig;
  const auto& world_from_cam = world.GroundTruth();
  StereoFrontend frontend(FrontendOptions(), rig);
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat left, right;
    world.Render(i, &left, &right);
    const Eigen::Isometry3d cur_from_prev =
        i > 0 ? world_from_cam[i].inverse() * world_from_cam[i - 1] : Eigen::Isometry3d::Identity();
    std::optional<Eigen::Isometry3d> prediction;
    if (predict && i > 0) prediction = cur_from_prev;
    const FrontendOutput out = frontend.Process(left, right, prediction);
    if (i == 0) continue;
    int correct = 0;
    for (const StereoCorrespondence& c : out.correspondences) correct += GroundTruthError(rig, cur_from_prev, c) < 2.0;
    const int n = static_cast<int>(out.correspondences.size());
    EXPECT_GE(n, 150) << "frame " << i;
    EXPECT_GE(correct, 0.95 * n) << "frame " << i << ": " << correct << " of " << n << " within 2 px";
    std::printf("synthetic street frame %d: %d circular matches, %d within 2 px (prediction %s)\n", i, n, correct,
                predict ? "on" : "off");
  }
}

TEST(FrontendSynthTest, StreetCircularMatchesAreCorrect) { RunStreet(false); }
TEST(FrontendSynthTest, StreetCircularMatchesAreCorrectWithPrediction) { RunStreet(true); }

}  // namespace
}  // namespace cforb
