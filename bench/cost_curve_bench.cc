// Cost curves of the frontend on KITTI 06 (frame 1 processed after frame 0, one thread): the per-stage time
// against the keypoints per image (bucketing off, ORB keeps exactly N) and against the image size (frames
// upscaled 1x, 1.5x, 2x with the rig scaled alike, default options). The window's curve against K is
// BM_SlidingWindowBA in solvers_bench. Tables and command lines: docs/results.md, "Speed".
//
//   build/bench/cost_curve_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <cstdlib>
#include <string>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "cforb/features/frontend.h"
#include "tests/features/kitti06.h"

namespace cforb {
namespace {

struct Frames {
  StereoRig rig;
  cv::Mat left[2], right[2];
};

Frames LoadScaled(double scale) {
  const char* env = std::getenv("CFORB_DATA_DIR");
  const std::string root = env != nullptr ? env : "/work/shared/data";
  Frames frames;
  frames.rig = testing::Kitti06Rig(root);
  for (int i = 0; i < 2; ++i) testing::LoadKitti06Frame(root, i, &frames.left[i], &frames.right[i]);
  if (scale != 1.0 && !frames.left[0].empty()) {
    for (int i = 0; i < 2; ++i) {
      cv::resize(frames.left[i], frames.left[i], cv::Size(), scale, scale, cv::INTER_LINEAR);
      cv::resize(frames.right[i], frames.right[i], cv::Size(), scale, scale, cv::INTER_LINEAR);
    }
    // Pixel centres map as x' = s (x + 0.5) - 0.5, so the principal point moves by the same rule.
    frames.rig.f *= scale;
    frames.rig.cu = scale * (frames.rig.cu + 0.5) - 0.5;
    frames.rig.cv = scale * (frames.rig.cv + 0.5) - 0.5;
  }
  return frames;
}

void RunFrame(benchmark::State& state, const Frames& frames, const FrontendOptions& options) {
  if (!frames.rig.IsValid() || frames.left[0].empty() || frames.right[1].empty()) {
    state.SkipWithError("KITTI 06 not found: set CFORB_DATA_DIR");
    return;
  }
  StereoFrontend frontend(options, frames.rig);
  FrontendStats sum;
  for (auto _ : state) {
    state.PauseTiming();
    frontend.Reset();
    frontend.Process(frames.left[0], frames.right[0]);
    state.ResumeTiming();
    const FrontendStats s = frontend.Process(frames.left[1], frames.right[1]).stats;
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
  state.counters["ms_detect"] = sum.ms_detect / n;
  state.counters["ms_describe"] = sum.ms_describe / n;
  state.counters["ms_stereo"] = sum.ms_stereo / n;
  state.counters["ms_circular"] = sum.ms_circular / n;
  state.counters["kp_left"] = sum.keypoints_left;
  state.counters["kp_right"] = sum.keypoints_right;
  state.counters["stereo"] = sum.stereo_matches;
  state.counters["circular"] = sum.circular_matches;
}

// Arg: ORB features per image, all kept (bucketing off on both images).
void BM_FrameVsKeypoints(benchmark::State& state) {
  static const Frames frames = LoadScaled(1.0);
  FrontendOptions options;
  options.parallel_left_right = false;
  options.extractor.orb_features = static_cast<int>(state.range(0));
  options.extractor.bucketing.max_per_cell = 0;
  options.right_max_per_cell = 0;
  RunFrame(state, frames, options);
}
BENCHMARK(BM_FrameVsKeypoints)->Arg(500)->Arg(1000)->Arg(2000)->Arg(4000)->Unit(benchmark::kMillisecond);

// Arg: image scale in percent; default options (bucketing on, so the kept keypoints grow with the area).
void BM_FrameVsImageSize(benchmark::State& state) {
  const double scale = state.range(0) / 100.0;
  const Frames frames = LoadScaled(scale);
  FrontendOptions options;
  options.parallel_left_right = false;
  RunFrame(state, frames, options);
}
BENCHMARK(BM_FrameVsImageSize)->Arg(100)->Arg(150)->Arg(200)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cforb

BENCHMARK_MAIN();
