// Fuzzes ReadKittiTrajectory: any input either throws InputError or yields finite rotations that survive a
// write/read round trip with the same number of rows.
#include <cstdint>

#include "cforb/io/error.h"
#include "cforb/io/trajectory_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = cforb::fuzz::WriteInput("kitti_poses", data, size);
  cforb::Trajectory poses;
  try {
    poses = cforb::ReadKittiTrajectory(path);
  } catch (const cforb::InputError&) {
    return 0;
  }
  CFORB_FUZZ_CHECK(!poses.empty());
  for (const auto& pose : poses) CFORB_FUZZ_CHECK(cforb::fuzz::IsSanePose(pose));
  // Every accepted trajectory must be writable and read back unchanged in length (%.17g keeps the values).
  cforb::WriteKittiTrajectory(path, poses);
  CFORB_FUZZ_CHECK(cforb::ReadKittiTrajectory(path).size() == poses.size());
  return 0;
}
