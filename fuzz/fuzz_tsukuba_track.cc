// Fuzzes ReadTsukubaCameraTrack (comma-separated X,Y,Z,A,B,C rows): InputError or finite, proper poses.
#include <cstdint>

#include "cforb/io/error.h"
#include "cforb/io/tsukuba.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = cforb::fuzz::WriteInput("tsukuba_track", data, size);
  cforb::Trajectory poses;
  try {
    poses = cforb::ReadTsukubaCameraTrack(path);
  } catch (const cforb::InputError&) {
    return 0;
  }
  CFORB_FUZZ_CHECK(!poses.empty());
  for (const auto& pose : poses) CFORB_FUZZ_CHECK(cforb::fuzz::IsSanePose(pose));
  return 0;
}
