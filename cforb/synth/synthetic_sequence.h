#pragma once
// The synthetic world seen through the StereoSequence interface: frames are rendered on demand instead of read
// from disk, so library users and tests can run the pipeline on it exactly as on a dataset.
#include <memory>

#include "cforb/io/stereo_sequence.h"
#include "cforb/synth/synthetic_world.h"

namespace cforb {

std::unique_ptr<StereoSequence> MakeSyntheticSequence(const SynthOptions& options, const std::string& name = "00");

}  // namespace cforb
