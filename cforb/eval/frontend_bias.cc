#include "cforb/eval/frontend_bias.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace cforb {

MotionBiasReport MeasureFrontendBias(const StereoSequence& sequence, const FrontendOptions& frontend_options,
                                     const MotionBiasOptions& bias_options, int max_frames) {
  const std::optional<Trajectory> truth = sequence.GroundTruth();
  if (!truth) throw std::invalid_argument("sequence " + sequence.Name() + " has no ground truth to measure against");
  const StereoCalibration& calibration = sequence.Calibration();
  MotionBiasAccumulator accumulator(bias_options, calibration.rig, calibration.width, calibration.height);
  StereoFrontend frontend(frontend_options, calibration.rig);
  const int frames = max_frames > 0 ? std::min(max_frames, sequence.NumFrames()) : sequence.NumFrames();
  for (int i = 0; i < frames; ++i) {
    const StereoFrame frame = sequence.LoadFrame(i);
    std::optional<Eigen::Isometry3d> prediction;
    if (i >= 2) prediction = (*truth)[i - 1].inverse() * (*truth)[i - 2];
    const FrontendOutput out = frontend.Process(frame.left, frame.right, prediction);
    if (i >= 1 && i >= bias_options.first_frame) {
      accumulator.Add(out.correspondences, (*truth)[i].inverse() * (*truth)[i - 1]);
    }
  }
  return accumulator.Report();
}

}  // namespace cforb
