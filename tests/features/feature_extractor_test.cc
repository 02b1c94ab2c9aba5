// ExtractFeatures (cforb/features/feature_extractor.h): where the kept keypoints land. A global cap before the
// bucketing ranks the whole image at once, so a weakly textured region loses its corners to a strongly textured
// one; without the cap (orb_features = 0, the default) the bucketing alone chooses and fills every cell that has
// corners. This is the imbalance behind KITTI 06's roll bias (docs/bias.md).
#include "cforb/features/feature_extractor.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace cforb {
namespace {

// Blurred uniform noise; the right half with a quarter of the contrast (fewer and weaker corners, as on grass
// beside a facade).
cv::Mat HalfWeakTexture() {
  cv::Mat image(300, 600, CV_8UC1);
  cv::RNG rng(11);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.2);
  cv::Mat weak = image.colRange(300, 600);
  weak.convertTo(weak, CV_8U, 0.25, 96.0);
  return image;
}

struct HalfCounts {
  int strong = 0;
  int weak = 0;
};

HalfCounts CountByHalf(const ExtractorOptions& options) {
  const cv::Mat image = HalfWeakTexture();
  auto detector = CreateDetector(options);
  auto descriptor = CreateDescriptor(options);
  const FeatureSet features = ExtractFeatures(image, options, *detector, *descriptor);
  EXPECT_EQ(features.descriptors.rows, static_cast<int>(features.keypoints.size()));
  HalfCounts counts;
  for (const cv::KeyPoint& kp : features.keypoints) ++(kp.pt.x < 300.0f ? counts.strong : counts.weak);
  return counts;
}

TEST(ExtractFeatures, WithoutCapBucketingFillsTheWeakHalf) {
  ExtractorOptions options;
  options.orb_fast_threshold = 10;  // the weak half has corners at this threshold, fewer than the strong half
  ASSERT_EQ(options.orb_features, 0) << "the default is uncapped";
  const HalfCounts uncapped = CountByHalf(options);
  options.orb_features = 2000;  // more than the strong half's bucketing keeps (6 x 6 cells x 16 = 576)
  const HalfCounts capped = CountByHalf(options);
  // Measured: uncapped 576 strong / 188 weak, capped 567 / 0. The Harris score grows with the fourth power of
  // the contrast, so every weak corner ranks below the strong half's and the cap removes all of them.
  EXPECT_EQ(uncapped.strong, 576);
  EXPECT_GE(uncapped.strong, capped.strong);
  EXPECT_GT(uncapped.weak, 150);
  EXPECT_EQ(capped.weak, 0);
}

TEST(ExtractFeatures, RejectsNegativeCap) {
  ExtractorOptions options;
  options.orb_features = -1;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
