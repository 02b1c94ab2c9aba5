// Rectification speed (docs/results.md, "Rectification"): one raw stereo pair remapped per iteration with the
// tables a StereoRectifier computes once, at EuRoC's 752x480 and at KITTI's 1241x376; the one-off table
// computation separately. Rectification happens inside StereoSequence::LoadFrame, so it counts as ms_load.
// CPU is the whole process (cv::remap runs on OpenCV's thread pool), the number to read on a loaded machine.
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "cforb/io/rectification.h"

namespace {

cforb::RawStereoCalibration Rig(int width, int height, double f) {
  cforb::RawStereoCalibration raw;
  raw.left = {f, f, 0.5 * width, 0.5 * height, cforb::DistortionModel::kRadialTangential,
              {-0.28, 0.074, 2e-4, 2e-5}, width, height};
  raw.right = raw.left;
  raw.right.distortion = {-0.283, 0.0745, -1e-4, -3.6e-5};
  raw.right_from_left.linear() =
      Eigen::AngleAxisd(0.015, Eigen::Vector3d(0.9, 0.3, 0.1).normalized()).toRotationMatrix();
  raw.right_from_left.translation() = Eigen::Vector3d(-0.11, 0.0004, -0.0009);
  return raw;
}

void Remap(benchmark::State& state, int width, int height, double f) {
  const cforb::StereoRectifier rectifier(Rig(width, height, f));
  cv::Mat raw_left(height, width, CV_8UC1), raw_right(height, width, CV_8UC1), left, right;
  cv::randu(raw_left, 0, 256);
  cv::randu(raw_right, 0, 256);
  for (auto _ : state) {
    rectifier.Rectify(raw_left, raw_right, &left, &right);
    benchmark::DoNotOptimize(left.data);
    benchmark::DoNotOptimize(right.data);
  }
}

void BM_RectifyPairEuroc752x480(benchmark::State& state) { Remap(state, 752, 480, 458.0); }
void BM_RectifyPairKitti1241x376(benchmark::State& state) { Remap(state, 1241, 376, 718.0); }

void BM_ComputeRectificationEuroc752x480(benchmark::State& state) {
  const cforb::RawStereoCalibration raw = Rig(752, 480, 458.0);
  for (auto _ : state) {
    const cforb::StereoRectifier rectifier(raw);
    benchmark::DoNotOptimize(&rectifier);
  }
}

}  // namespace

BENCHMARK(BM_RectifyPairEuroc752x480)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_RectifyPairKitti1241x376)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_ComputeRectificationEuroc752x480)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK_MAIN();
