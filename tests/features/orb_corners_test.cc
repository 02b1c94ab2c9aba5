// OrbCornerDetector (cforb/features/orb_corners.h) against the cv::ORB it stands in for: the same keypoints, in
// the same order, with identical pt, size, response and octave, on a textured synthetic image and on KITTI 06.
#include "cforb/features/orb_corners.h"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/testing/test_data.h"

namespace cforb {
namespace {

std::vector<cv::KeyPoint> DetectWithOrb(const cv::Mat& image, const OrbCornerOptions& o) {
  std::vector<cv::KeyPoint> keypoints;
  // cv::ORB needs a cap; one no image reaches stands for OrbCornerDetector's 0 (no cap).
  const int nfeatures = o.max_features > 0 ? o.max_features : 1 << 24;
  cv::ORB::create(nfeatures, 1.2f, 1, o.edge_threshold, 0, 2, cv::ORB::HARRIS_SCORE, o.patch_size, o.fast_threshold)
      ->detect(image, keypoints);
  return keypoints;
}

std::vector<cv::KeyPoint> DetectWithCorners(const cv::Mat& image, const OrbCornerOptions& o) {
  std::vector<cv::KeyPoint> keypoints;
  OrbCornerDetector::create(o)->detect(image, keypoints);
  return keypoints;
}

void ExpectSame(const std::vector<cv::KeyPoint>& orb, const std::vector<cv::KeyPoint>& ours) {
  ASSERT_EQ(ours.size(), orb.size());
  int differing = 0;
  for (size_t i = 0; i < orb.size(); ++i) {
    const bool same = ours[i].pt == orb[i].pt && ours[i].size == orb[i].size &&
                      ours[i].response == orb[i].response && ours[i].octave == orb[i].octave;
    differing += same ? 0 : 1;
    EXPECT_EQ(ours[i].angle, -1.0f);
  }
  EXPECT_EQ(differing, 0) << "of " << orb.size();
}

// With AVX2 (where the CPU has it) and with the SSE2 / portable paths forced.
void ExpectSameAsOrb(const cv::Mat& image, const OrbCornerOptions& options) {
  const std::vector<cv::KeyPoint> orb = DetectWithOrb(image, options);
  for (bool allow_avx2 : {true, false}) {
    SCOPED_TRACE(allow_avx2 ? "AVX2 allowed" : "AVX2 not allowed");
    OrbCornerOptions with = options;
    with.allow_avx2 = allow_avx2;
    ExpectSame(orb, DetectWithCorners(image, with));
  }
}

// Blurred uniform noise: thousands of FAST corners, more than max_features, so both cuts are exercised.
cv::Mat TexturedImage() {
  cv::Mat image(370, 600, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.2);
  return image;
}

TEST(OrbCornerDetector, SameKeypointsAsOrbOnTexture) {
  const cv::Mat image = TexturedImage();
  OrbCornerOptions options;
  options.max_features = 800;
  options.fast_threshold = 10;
  ASSERT_GT(DetectWithOrb(image, options).size(), 700u);
  ExpectSameAsOrb(image, options);
  options.edge_threshold = 12;  // FAST runs on the interior from 4 px: its margin right at FAST's reach
  ExpectSameAsOrb(image, options);
  options.edge_threshold = OrbCornerOptions::kMinEdgeThreshold;  // Harris block right at the image border
  ExpectSameAsOrb(image, options);
}

TEST(OrbCornerDetector, UncappedKeepsEveryCornerAsOrbWithoutCut) {
  const cv::Mat image = TexturedImage();
  OrbCornerOptions options;
  options.max_features = 0;
  std::vector<cv::KeyPoint> fast;
  cv::FAST(image, fast, options.fast_threshold, true);
  cv::KeyPointsFilter::runByImageBorder(fast, image.size(), options.edge_threshold);
  options.max_features = static_cast<int>(fast.size()) / 2;
  const size_t capped = DetectWithCorners(image, options).size();
  options.max_features = 0;
  EXPECT_EQ(DetectWithCorners(image, options).size(), fast.size());
  EXPECT_LT(capped, fast.size());
  ExpectSameAsOrb(image, options);
}

TEST(OrbCornerDetector, SameKeypointsAsOrbOnKitti06) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  for (const char* camera : {"image_0", "image_1"}) {
    for (int frame : {0, 25}) {
      char name[96];
      std::snprintf(name, sizeof(name), "/kitti/sequences/06/%s/%06d.png", camera, frame);
      const cv::Mat image = cv::imread(root + name, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(image.empty()) << root + name;
      SCOPED_TRACE(name);
      OrbCornerOptions options;  // threshold 20, border 31 as CFORB's defaults
      ExpectSameAsOrb(image, options);  // capped at 3000
      options.max_features = 0;         // CFORB's default extractor: no cap
      ExpectSameAsOrb(image, options);
    }
  }
}

TEST(OrbCornerDetector, RejectsBadOptionsAndUse) {
  OrbCornerOptions options;
  options.edge_threshold = OrbCornerOptions::kMinEdgeThreshold - 1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  const cv::Mat image = TexturedImage();
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  auto detector = OrbCornerDetector::create();
  EXPECT_THROW(detector->detectAndCompute(image, cv::noArray(), keypoints, descriptors), std::invalid_argument);
  cv::Mat color(32, 32, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THROW(detector->detect(color, keypoints), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
