#include "cforb/synth/synthetic_sequence.h"

#include <string>
#include <utility>

namespace cforb {
namespace {

class SyntheticSequence : public StereoSequence {
 public:
  SyntheticSequence(const SynthOptions& options, std::string name)
      : world_(options), name_(std::move(name)), timestamps_(world_.Timestamps()) {}

  std::string Name() const override { return name_; }
  int NumFrames() const override { return world_.NumFrames(); }
  const StereoCalibration& Calibration() const override { return world_.Calibration(); }
  const std::vector<double>& Timestamps() const override { return timestamps_; }
  StereoFrame LoadFrame(int i) const override {
    StereoFrame frame;
    frame.index = i;
    frame.timestamp = timestamps_.at(i);
    world_.Render(i, &frame.left, &frame.right);
    return frame;
  }
  std::optional<Trajectory> GroundTruth() const override { return world_.GroundTruth(); }

 private:
  SyntheticWorld world_;
  std::string name_;
  std::vector<double> timestamps_;
};

}  // namespace

std::unique_ptr<StereoSequence> MakeSyntheticSequence(const SynthOptions& options, const std::string& name) {
  return std::make_unique<SyntheticSequence>(options, name);
}

}  // namespace cforb
