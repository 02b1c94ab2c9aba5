#include <stdexcept>

#include <gtest/gtest.h>

#include "cforb/features/frontend.h"

namespace cforb {
namespace {

template <typename Mutate>
void ExpectRejected(Mutate mutate) {
  FrontendOptions options;
  mutate(options);
  EXPECT_THROW(options.Check(), std::invalid_argument);
  EXPECT_THROW(StereoFrontend(options, StereoRig{700, 600, 180, 0.5}), std::invalid_argument);
}

TEST(FrontendOptionsTest, DefaultsPass) {
  EXPECT_NO_THROW(FrontendOptions().Check());
  EXPECT_NO_THROW(StereoFrontend(FrontendOptions(), StereoRig{700, 600, 180, 0.5}));
}

TEST(FrontendOptionsTest, RejectsBadValues) {
  ExpectRejected([](FrontendOptions& o) { o.extractor.orb_features = -1; });
  ExpectRejected([](FrontendOptions& o) { o.extractor.orb_levels = 0; });
  ExpectRejected([](FrontendOptions& o) { o.extractor.orb_scale_factor = 1.0; });
  ExpectRejected([](FrontendOptions& o) { o.extractor.orb_fast_threshold = 0; });
  ExpectRejected([](FrontendOptions& o) { o.extractor.brisk_threshold = 0; });
  ExpectRejected([](FrontendOptions& o) { o.extractor.bucketing.cell_size = 0; });
  ExpectRejected([](FrontendOptions& o) { o.extractor.bucketing.max_per_cell = -2; });
  ExpectRejected([](FrontendOptions& o) { o.stereo.max_disparity = -1; });
  ExpectRejected([](FrontendOptions& o) { o.stereo.ratio = 0; });
  ExpectRejected([](FrontendOptions& o) { o.circular.prev_left_window_half = 0; });
  ExpectRejected([](FrontendOptions& o) { o.circular.predicted_window_half = -5; });
  ExpectRejected([](FrontendOptions& o) { o.circular.max_distance_fraction = 2; });
  ExpectRejected([](FrontendOptions& o) { o.min_triangulation_disparity = 0; });
  ExpectRejected([](FrontendOptions& o) { o.cascade_coarse_threshold = 129; });
}

TEST(FrontendOptionsTest, RejectsBadRigAndImages) {
  EXPECT_THROW(StereoFrontend(FrontendOptions(), StereoRig{700, 600, 180, 0.0}), std::invalid_argument);
  StereoFrontend frontend(FrontendOptions(), StereoRig{700, 600, 180, 0.5});
  const cv::Mat gray(100, 200, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(frontend.Process(cv::Mat(), gray), std::invalid_argument);
  EXPECT_THROW(frontend.Process(gray, cv::Mat(100, 200, CV_8UC3)), std::invalid_argument);
  EXPECT_THROW(frontend.Process(gray, cv::Mat(100, 201, CV_8UC1)), std::invalid_argument);
  EXPECT_NO_THROW(frontend.Process(gray, gray));  // blank images: no features, no crash
  EXPECT_THROW(frontend.Process(cv::Mat(120, 200, CV_8UC1), cv::Mat(120, 200, CV_8UC1)), std::invalid_argument);
}

}  // namespace
}  // namespace cforb
