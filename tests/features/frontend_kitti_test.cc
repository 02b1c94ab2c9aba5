// The frontend on real KITTI 06 frames (issue 3, "Tests and figures"). Bounds were measured with the default
// options on frames 0-5; see docs/frontend.md.
#include <algorithm>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>

#include "cforb/features/frontend.h"
#include "tests/features/kitti06.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

constexpr int kFrames = 6;  // 5 consecutive pairs

// Largest of the left and right reprojection errors of a correspondence under the true cur_from_prev.
double GroundTruthError(const StereoRig& rig, const Eigen::Isometry3d& cur_from_prev, const StereoCorrespondence& c) {
  const Eigen::Vector3d p = cur_from_prev * c.point_in_prev;
  double left[2], right[2];
  ProjectStereo(rig, p.data(), left, right);
  return std::max((Eigen::Vector2d(left[0], left[1]) - c.left_in_cur).norm(),
                  (Eigen::Vector2d(right[0], right[1]) - c.right_in_cur).norm());
}

struct PairResult {
  FrontendOutput output;
  Eigen::Isometry3d cur_from_prev;
};

std::vector<PairResult> RunKitti06(const std::string& root, const FrontendOptions& options, bool predict) {
  const StereoRig rig = testing::Kitti06Rig(root);
  const auto poses = testing::Kitti06Poses(root);
  StereoFrontend frontend(options, rig);
  std::vector<PairResult> results;
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat left, right;
    testing::LoadKitti06Frame(root, i, &left, &right);
    EXPECT_FALSE(left.empty() || right.empty()) << "frame " << i;
    const Eigen::Isometry3d cur_from_prev = i > 0 ? poses[i].inverse() * poses[i - 1] : Eigen::Isometry3d::Identity();
    std::optional<Eigen::Isometry3d> prediction;
    if (predict && i > 0) prediction = cur_from_prev;
    FrontendOutput out = frontend.Process(left, right, prediction);
    if (i == 0) {
      EXPECT_TRUE(out.correspondences.empty());
      continue;
    }
    results.push_back({std::move(out), cur_from_prev});
  }
  return results;
}

void ExpectGoodPairs(const std::string& root, const std::vector<PairResult>& results, int min_matches,
                     double min_fraction_within_5px) {
  const StereoRig rig = testing::Kitti06Rig(root);
  const FrontendOptions defaults;
  ASSERT_EQ(results.size(), static_cast<size_t>(kFrames - 1));
  for (size_t k = 0; k < results.size(); ++k) {
    const Correspondences& corr = results[k].output.correspondences;
    EXPECT_GE(static_cast<int>(corr.size()), min_matches) << "pair " << k;
    EXPECT_EQ(results[k].output.stats.circular_matches, static_cast<int>(corr.size()));
    int within = 0;
    for (const StereoCorrespondence& c : corr) {
      // Both stereo pairs of every loop obey the vertical and horizontal constraints.
      for (const auto& [l, r] : {std::pair(c.left_in_cur, c.right_in_cur), std::pair(c.left_in_prev, c.right_in_prev)}) {
        EXPECT_LE(std::abs(l.y() - r.y()), defaults.stereo.max_vertical_px);
        EXPECT_GE(l.x() - r.x(), defaults.stereo.min_disparity);
        EXPECT_LE(l.x() - r.x(), defaults.stereo.max_disparity);
      }
      EXPECT_GE(c.left_in_prev.x() - c.right_in_prev.x(), defaults.min_triangulation_disparity);
      EXPECT_NEAR(c.point_in_prev.z(), rig.f * rig.baseline / (c.left_in_prev.x() - c.right_in_prev.x()), 1e-9);
      // KITTI's ground truth itself is off by about 1.5 px here (the mean signed error of a frame is 1.3-1.9 px
      // in u, the same for all points), so correctness is judged at 5 px.
      if (GroundTruthError(rig, results[k].cur_from_prev, c) < 5.0) ++within;
    }
    EXPECT_GE(within, min_fraction_within_5px * corr.size()) << "pair " << k << ": " << within << " of " << corr.size();
    std::printf("KITTI 06 pair %zu: %zu circular matches, %d within 5 px\n", k, corr.size(), within);
  }
}

TEST(FrontendKittiTest, CircularMatchesWithoutPrediction) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  // Measured: 250-329 loops per pair, 95.3 % or more within 5 px (210-257 and 94.9 % with orb_features = 3000).
  ExpectGoodPairs(root, RunKitti06(root, FrontendOptions(), false), 230, 0.94);
}

TEST(FrontendKittiTest, CircularMatchesWithPrediction) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  // Measured: 275-352 loops per pair, 95.6 % or more within 5 px (231-274 and 94.9 % with orb_features = 3000).
  ExpectGoodPairs(root, RunKitti06(root, FrontendOptions(), true), 255, 0.94);
}

TEST(FrontendKittiTest, StereoMatchesObeyTheConstraints) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  cv::Mat left, right;
  testing::LoadKitti06Frame(root, 0, &left, &right);
  ExtractorOptions options;
  auto detector = CreateDetector(options);
  auto descriptor = CreateDescriptor(options);
  const FeatureSet l = ExtractFeatures(left, options, *detector, *descriptor);
  const FeatureSet r = ExtractFeatures(right, options, *detector, *descriptor);
  ASSERT_EQ(l.descriptors.rows, static_cast<int>(l.keypoints.size()));
  ASSERT_EQ(l.descriptors.cols, 64);
  StereoMatchOptions stereo;
  DescriptorDistance distance;
  const auto matches = MatchStereo(l, r, distance, stereo);
  EXPECT_GT(matches.size(), 0.3 * l.keypoints.size());
  std::set<int> rights;
  for (const StereoMatch& m : matches) {
    const cv::Point2f& pl = l.keypoints[m.left].pt;
    const cv::Point2f& pr = r.keypoints[m.right].pt;
    EXPECT_LE(std::abs(pl.y - pr.y), stereo.max_vertical_px);
    EXPECT_GE(pl.x - pr.x, stereo.min_disparity);
    EXPECT_LE(pl.x - pr.x, stereo.max_disparity);
    EXPECT_TRUE(rights.insert(m.right).second) << "mutual matching gives each right feature one partner";
  }
}

TEST(FrontendKittiTest, TrackIdsPersistAcrossFrames) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  const auto results = RunKitti06(root, FrontendOptions(), false);
  int continued = 0;
  for (size_t k = 0; k < results.size(); ++k) {
    std::set<int64_t> ids;
    for (const auto& c : results[k].output.correspondences) {
      EXPECT_GE(c.track_id, 0);
      EXPECT_TRUE(ids.insert(c.track_id).second) << "track ids are unique within a frame";
    }
    if (k == 0) continue;
    // A feature seen as current in pair k-1 and as previous in pair k is the same stereo match: same id.
    for (const auto& before : results[k - 1].output.correspondences) {
      for (const auto& now : results[k].output.correspondences) {
        if (now.left_in_prev == before.left_in_cur && now.right_in_prev == before.right_in_cur) {
          EXPECT_EQ(now.track_id, before.track_id);
          ++continued;
        }
      }
    }
  }
  std::printf("KITTI 06 frames 0-5: %d correspondences continue a track of the previous pair\n", continued);
  EXPECT_GT(continued, 500);  // measured 568 (491 with orb_features = 3000)
}

TEST(FrontendKittiTest, DeterministicAndParallelEqualsSerial) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  FrontendOptions serial;
  serial.parallel_left_right = false;
  const auto a = RunKitti06(root, FrontendOptions(), false);
  const auto b = RunKitti06(root, serial, false);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].output.correspondences.size(), b[k].output.correspondences.size());
    for (size_t i = 0; i < a[k].output.correspondences.size(); ++i) {
      const auto& x = a[k].output.correspondences[i];
      const auto& y = b[k].output.correspondences[i];
      EXPECT_EQ(x.left_in_cur, y.left_in_cur);
      EXPECT_EQ(x.right_in_prev, y.right_in_prev);
      EXPECT_EQ(x.point_in_prev, y.point_in_prev);
      EXPECT_EQ(x.track_id, y.track_id);
    }
  }
}

TEST(FrontendKittiTest, ResetForgetsThePreviousFrame) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  StereoFrontend frontend(FrontendOptions(), testing::Kitti06Rig(root));
  cv::Mat left, right;
  testing::LoadKitti06Frame(root, 0, &left, &right);
  frontend.Process(left, right);
  testing::LoadKitti06Frame(root, 1, &left, &right);
  EXPECT_FALSE(frontend.Process(left, right).correspondences.empty());
  frontend.Reset();
  const FrontendOutput out = frontend.Process(left, right);
  EXPECT_TRUE(out.correspondences.empty());
  EXPECT_GT(out.stats.stereo_matches, 0);
}

}  // namespace
}  // namespace cforb
