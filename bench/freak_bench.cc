// Time to describe 1000 cv::ORB keypoints of one 1226x370 KITTI 06 frame with CFORB's FREAK (integral image
// included), next to cv::ORB and cv::BRISK descriptors on the same keypoints. Data root: env CFORB_DATA_DIR,
// default /work/shared/data.
#include <cstdlib>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cforb/features/freak.h"

namespace {

struct Frame {
  cv::Mat image;
  std::vector<cv::KeyPoint> keypoints;
};

const Frame& KittiFrame() {
  static const Frame frame = [] {
    const char* env = std::getenv("CFORB_DATA_DIR");
    const std::string root = env != nullptr ? env : "/work/shared/data";
    Frame f;
    f.image = cv::imread(root + "/kitti/sequences/06/image_0/000000.png", cv::IMREAD_GRAYSCALE);
    if (!f.image.empty()) cv::ORB::create(1000)->detect(f.image, f.keypoints);
    return f;
  }();
  return frame;
}

void Describe(benchmark::State& state, const cv::Ptr<cv::Feature2D>& extractor) {
  const Frame& frame = KittiFrame();
  if (frame.image.empty()) {
    state.SkipWithError("KITTI 06 frame 000000 not found (set CFORB_DATA_DIR)");
    return;
  }
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  for (auto _ : state) {
    keypoints = frame.keypoints;
    extractor->compute(frame.image, keypoints, descriptors);
    benchmark::DoNotOptimize(descriptors.data);
  }
  state.counters["keypoints_in"] = static_cast<double>(frame.keypoints.size());
  state.counters["described"] = descriptors.rows;
}

// The integral image alone: the share of FREAK's time that does not depend on the keypoint count.
void BM_FreakIntegralImage(benchmark::State& state) {
  const Frame& frame = KittiFrame();
  if (frame.image.empty()) {
    state.SkipWithError("KITTI 06 frame 000000 not found (set CFORB_DATA_DIR)");
    return;
  }
  for (auto _ : state) {
    cv::Mat integral = cforb::FreakPattern::Integral(frame.image);
    benchmark::DoNotOptimize(integral.data);
  }
}

void BM_FreakDescribe(benchmark::State& state) { Describe(state, cforb::Freak::create()); }
// The kernels before AVX-512 (FreakOptions::allow_avx512 = false; the same as the default on a CPU without it).
void BM_FreakDescribeAvx2(benchmark::State& state) {
  cforb::FreakOptions options;
  options.allow_avx512 = false;
  Describe(state, cforb::Freak::create(options));
}
// The sub-pixel boxes (FreakOptions::integer_boxes = false), the default before the third speed round.
void BM_FreakDescribeSubPixel(benchmark::State& state) {
  cforb::FreakOptions options;
  options.integer_boxes = false;
  Describe(state, cforb::Freak::create(options));
}
void BM_OrbDescribe(benchmark::State& state) { Describe(state, cv::ORB::create()); }
void BM_BriskDescribe(benchmark::State& state) { Describe(state, cv::BRISK::create()); }

BENCHMARK(BM_FreakIntegralImage)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FreakDescribe)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FreakDescribeAvx2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FreakDescribeSubPixel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrbDescribe)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BriskDescribe)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
