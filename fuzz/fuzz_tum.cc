// Fuzzes ReadTumTrajectory: any input either throws InputError or yields one finite timestamp per sane pose.
#include <cmath>
#include <cstdint>

#include "cforb/io/error.h"
#include "cforb/io/trajectory_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = cforb::fuzz::WriteInput("tum", data, size);
  cforb::Trajectory poses;
  std::vector<double> times;
  try {
    poses = cforb::ReadTumTrajectory(path, &times);
  } catch (const cforb::InputError&) {
    return 0;
  }
  CFORB_FUZZ_CHECK(!poses.empty());
  CFORB_FUZZ_CHECK(times.size() == poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    CFORB_FUZZ_CHECK(cforb::fuzz::IsSanePose(poses[i]));
    CFORB_FUZZ_CHECK(std::isfinite(times[i]));
  }
  return 0;
}
