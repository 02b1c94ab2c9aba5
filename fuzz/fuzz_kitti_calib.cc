// Fuzzes ReadKittiCalib + RigFromKittiCalib: any input either throws InputError or yields a valid rig.
#include <cstdint>

#include "cforb/io/error.h"
#include "cforb/io/kitti_calib.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& path = cforb::fuzz::WriteInput("kitti_calib", data, size);
  std::map<std::string, cforb::ProjectionMatrix> calib;
  try {
    calib = cforb::ReadKittiCalib(path);
  } catch (const cforb::InputError&) {
    return 0;  // rejected with the project's one-line message: the expected outcome for most inputs
  }
  CFORB_FUZZ_CHECK(!calib.empty());
  for (const auto& [label, matrix] : calib) CFORB_FUZZ_CHECK(matrix.allFinite());
  for (const cforb::KittiCamera camera : {cforb::KittiCamera::kGray, cforb::KittiCamera::kColor}) {
    try {
      const cforb::StereoRig rig = cforb::RigFromKittiCalib(calib, camera, path);
      CFORB_FUZZ_CHECK(rig.IsValid());  // the pipeline trusts this rig without checking it again
    } catch (const cforb::InputError&) {
    }
  }
  return 0;
}
