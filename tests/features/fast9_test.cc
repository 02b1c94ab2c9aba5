// DetectFast9 (cforb/features/fast9.h) against what it replaces, cv::FAST(image, kps, t, true) followed by
// KeyPointsFilter::runByImageBorder: every field of every keypoint, in order, for each path (scalar, SSE2, AVX2)
// on KITTI 06 and on synthetic images built to hit the edge cases (plateaus of equal scores, saturated pixels,
// images narrower than a vector, a sub-matrix with a row step wider than its width).
#include "cforb/features/fast9.h"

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

std::vector<cv::KeyPoint> Reference(const cv::Mat& image, int threshold, int border) {
  std::vector<cv::KeyPoint> keypoints;
  cv::FAST(image, keypoints, threshold, true);
  cv::KeyPointsFilter::runByImageBorder(keypoints, image.size(), border);
  return keypoints;
}

bool Same(const cv::KeyPoint& a, const cv::KeyPoint& b) {
  return a.pt == b.pt && a.size == b.size && a.angle == b.angle && a.response == b.response &&
         a.octave == b.octave && a.class_id == b.class_id;
}

// Every available path against cv::FAST; returns the reference count so callers can check they tested something.
size_t ExpectSameAsCvFast(const cv::Mat& image, int threshold, int border) {
  const std::vector<cv::KeyPoint> expected = Reference(image, threshold, border);
  for (Fast9Path path :
       {Fast9Path::kScalar, Fast9Path::kSse2, Fast9Path::kAvx2, Fast9Path::kAvx512, Fast9Path::kAuto}) {
    if (!Fast9PathAvailable(path)) continue;
    SCOPED_TRACE("path " + std::to_string(static_cast<int>(path)) + ", threshold " + std::to_string(threshold) +
                 ", border " + std::to_string(border));
    std::vector<cv::KeyPoint> ours = {cv::KeyPoint(1.f, 2.f, 3.f)};  // must be cleared
    DetectFast9(image, threshold, border, &ours, path);
    EXPECT_EQ(ours.size(), expected.size());
    int differing = 0;
    for (size_t i = 0; i < std::min(ours.size(), expected.size()); ++i) differing += Same(ours[i], expected[i]) ? 0 : 1;
    EXPECT_EQ(differing, 0) << "of " << expected.size();
  }
  return expected.size();
}

cv::Mat BlurredNoise(cv::Size size, uint64_t seed, double sigma) {
  cv::Mat image(size, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  if (sigma > 0) cv::GaussianBlur(image, image, cv::Size(5, 5), sigma);
  return image;
}

TEST(Fast9, SameAsCvFastOnBlurredNoise) {
  const cv::Mat image = BlurredNoise({600, 370}, 7, 1.2);
  EXPECT_GT(ExpectSameAsCvFast(image, 10, 31), 1000u);
  for (int border : {4, 5, 12, 31}) ExpectSameAsCvFast(image, 20, border);
  for (int threshold : {1, 3, 40, 90}) ExpectSameAsCvFast(image, threshold, 8);
}

TEST(Fast9, SameAsCvFastOnPlateausAndSaturatedPixels) {
  // Few grey levels: many corners with equal scores side by side, so the strict suppression decides; raw
  // uniform noise: pixels at 0 and 255 and scores up to 254.
  cv::Mat levels = BlurredNoise({333, 211}, 3, 0.0);
  levels.forEach<uchar>([](uchar& v, const int*) { v = static_cast<uchar>(v / 64 * 85); });
  EXPECT_GT(ExpectSameAsCvFast(levels, 20, 4), 100u);
  ExpectSameAsCvFast(levels, 84, 4);
  const cv::Mat noise = BlurredNoise({257, 97}, 5, 0.0);
  EXPECT_GT(ExpectSameAsCvFast(noise, 1, 4), 100u);
  ExpectSameAsCvFast(noise, 200, 4);
  ExpectSameAsCvFast(noise, 255, 4);
}

TEST(Fast9, SameAsCvFastOnSmallImagesAndSubMatrices) {
  const cv::Mat image = BlurredNoise({300, 120}, 11, 0.8);
  // Widths around one and two vectors of either path, and down to the smallest image that keeps a column.
  for (int width : {9, 10, 11, 20, 37, 38, 39, 40, 41, 45, 70, 71, 72, 73}) {
    ExpectSameAsCvFast(image(cv::Rect(0, 0, width, 60)).clone(), 10, 4);
  }
  ExpectSameAsCvFast(image(cv::Rect(0, 0, 8, 60)).clone(), 10, 4);  // no column left: nothing, as runByImageBorder
  // A view into a wider image: the row step is not the width, and the pixels right of the view must be ignored.
  const cv::Mat view = image(cv::Rect(13, 7, 201, 99));
  ASSERT_FALSE(view.isContinuous());
  EXPECT_GT(ExpectSameAsCvFast(view, 10, 4), 50u);
  ExpectSameAsCvFast(view, 10, 31);
}

TEST(Fast9, SameAsCvFastOnKitti06) {
  CFORB_DATA_ROOT_OR_SKIP(root);
  for (const char* camera : {"image_0", "image_1"}) {
    for (int frame : {0, 25, 50}) {
      char name[96];
      std::snprintf(name, sizeof(name), "/kitti/sequences/06/%s/%06d.png", camera, frame);
      const cv::Mat image = cv::imread(root + name, cv::IMREAD_GRAYSCALE);
      ASSERT_FALSE(image.empty()) << root + name;
      SCOPED_TRACE(name);
      EXPECT_GT(ExpectSameAsCvFast(image, 20, 31), 3000u);  // CFORB's defaults
      ExpectSameAsCvFast(image, 7, 4);
    }
  }
}

TEST(Fast9, RejectsBadArguments) {
  const cv::Mat image = BlurredNoise({64, 64}, 1, 1.0);
  std::vector<cv::KeyPoint> keypoints;
  EXPECT_THROW(DetectFast9(image, 20, 3, &keypoints), std::invalid_argument);
  EXPECT_THROW(DetectFast9(image, 0, 31, &keypoints), std::invalid_argument);
  EXPECT_THROW(DetectFast9(image, 256, 31, &keypoints), std::invalid_argument);
  EXPECT_THROW(DetectFast9(cv::Mat(), 20, 31, &keypoints), std::invalid_argument);
  EXPECT_THROW(DetectFast9(cv::Mat(64, 64, CV_8UC3, cv::Scalar::all(0)), 20, 31, &keypoints), std::invalid_argument);
  if (!Fast9PathAvailable(Fast9Path::kAvx2)) {
    EXPECT_THROW(DetectFast9(image, 20, 31, &keypoints, Fast9Path::kAvx2), std::invalid_argument);
  }
  if (!Fast9PathAvailable(Fast9Path::kAvx512)) {
    EXPECT_THROW(DetectFast9(image, 20, 31, &keypoints, Fast9Path::kAvx512), std::invalid_argument);
  }
}

}  // namespace
}  // namespace cforb
