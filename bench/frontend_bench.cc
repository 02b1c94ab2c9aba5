// Frontend speed on one KITTI 06 stereo frame (1226x370): each stage alone, then a whole Process() call (frame 1
// matched against frame 0). Reads the shared data (env CFORB_DATA_DIR, default /work/shared/data).
//
//   build-X/bench/frontend_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include "cforb/features/frontend.h"
#include "tests/features/kitti06.h"

namespace cforb {
namespace {

struct Kitti06 {
  std::string root;
  StereoRig rig;
  cv::Mat left[2], right[2];

  Kitti06() {
    const char* env = std::getenv("CFORB_DATA_DIR");
    root = env != nullptr ? env : "/work/shared/data";
    rig = testing::Kitti06Rig(root);
    for (int i = 0; i < 2; ++i) testing::LoadKitti06Frame(root, i, &left[i], &right[i]);
  }
  bool Ok() const { return rig.IsValid() && !left[0].empty() && !right[1].empty(); }
};

const Kitti06& Data() {
  static const Kitti06 data;
  return data;
}

#define SKIP_WITHOUT_DATA(state)                                          \
  if (!Data().Ok()) {                                                     \
    state.SkipWithError("KITTI 06 not found: set CFORB_DATA_DIR"); \
    return;                                                               \
  }

void BM_DetectAndBucket(benchmark::State& state) {
  SKIP_WITHOUT_DATA(state);
  const ExtractorOptions options;
  auto detector = CreateDetector(options);
  std::vector<cv::KeyPoint> keypoints;
  for (auto _ : state) {
    detector->detect(Data().left[1], keypoints);
    benchmark::DoNotOptimize(BucketKeypoints(keypoints, Data().left[1].size(), options.bucketing));
  }
}
BENCHMARK(BM_DetectAndBucket)->Unit(benchmark::kMillisecond);

void BM_DescribeFreak(benchmark::State& state) {
  SKIP_WITHOUT_DATA(state);
  const ExtractorOptions options;
  auto detector = CreateDetector(options);
  auto descriptor = CreateDescriptor(options);
  std::vector<cv::KeyPoint> all;
  detector->detect(Data().left[1], all);
  std::vector<cv::KeyPoint> kept;
  for (int i : BucketKeypoints(all, Data().left[1].size(), options.bucketing)) kept.push_back(all[i]);
  cv::Mat descriptors;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> keypoints = kept;
    descriptor->compute(Data().left[1], keypoints, descriptors);
  }
  state.counters["keypoints"] = static_cast<double>(kept.size());
}
BENCHMARK(BM_DescribeFreak)->Unit(benchmark::kMillisecond);

void BM_StereoMatch(benchmark::State& state) {
  SKIP_WITHOUT_DATA(state);
  const ExtractorOptions options;
  auto detector = CreateDetector(options);
  auto descriptor = CreateDescriptor(options);
  ExtractorOptions right_options = options;
  right_options.bucketing.max_per_cell = FrontendOptions().right_max_per_cell;  // as StereoFrontend does
  const FeatureSet left = ExtractFeatures(Data().left[1], options, *detector, *descriptor);
  const FeatureSet right = ExtractFeatures(Data().right[1], right_options, *detector, *descriptor);
  DescriptorDistance distance;
  distance.coarse_threshold = FrontendOptions().cascade_coarse_threshold;
  size_t matches = 0;
  for (auto _ : state) matches = MatchStereo(left, right, distance, StereoMatchOptions()).size();
  state.counters["matches"] = static_cast<double>(matches);
}
BENCHMARK(BM_StereoMatch)->Unit(benchmark::kMillisecond);

// The whole frame: frame 0 is processed untimed, then frame 1 is timed. Arg: 1 = with a motion prediction.
void BM_ProcessFrame(benchmark::State& state, bool parallel) {
  SKIP_WITHOUT_DATA(state);
  FrontendOptions options;
  options.parallel_left_right = parallel;
  StereoFrontend frontend(options, Data().rig);
  std::optional<Eigen::Isometry3d> prediction;
  if (state.range(0) == 1) {
    const auto poses = testing::Kitti06Poses(Data().root);
    prediction = poses[1].inverse() * poses[0];
  }
  FrontendStats sum;
  for (auto _ : state) {
    state.PauseTiming();
    frontend.Reset();
    frontend.Process(Data().left[0], Data().right[0]);
    state.ResumeTiming();
    const FrontendStats s = frontend.Process(Data().left[1], Data().right[1], prediction).stats;
    sum.ms_extract_wall += s.ms_extract_wall;
    sum.ms_detect += s.ms_detect;
    sum.ms_describe += s.ms_describe;
    sum.ms_stereo += s.ms_stereo;
    sum.ms_circular += s.ms_circular;
    sum.keypoints_left = s.keypoints_left;
    sum.keypoints_right = s.keypoints_right;
    sum.stereo_matches = s.stereo_matches;
    sum.circular_matches = s.circular_matches;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["ms_extract_wall"] = sum.ms_extract_wall / n;
  state.counters["ms_detect_sum"] = sum.ms_detect / n;
  state.counters["ms_describe_sum"] = sum.ms_describe / n;
  state.counters["ms_stereo"] = sum.ms_stereo / n;
  state.counters["ms_circular"] = sum.ms_circular / n;
  state.counters["kp_left"] = sum.keypoints_left;
  state.counters["kp_right"] = sum.keypoints_right;
  state.counters["stereo"] = sum.stereo_matches;
  state.counters["circular"] = sum.circular_matches;
}
BENCHMARK_CAPTURE(BM_ProcessFrame, parallel, true)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ProcessFrame, serial, false)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace cforb

BENCHMARK_MAIN();
