#pragma once
// New Tsukuba Stereo Dataset ground truth: groundtruth/camera_track.txt, one "X,Y,Z,A,B,C" line per frame,
// position in cm of the middle of the 10 cm baseline, Euler angles in degrees (convention in docs/datasets.md).
#include <string>

#include "cforb/io/trajectory_io.h"
#include "solvers/stereo_rig.h"

namespace cforb {

constexpr double kTsukubaBaselineM = 0.10;
// Published intrinsics of the dataset: 640x480, f = 615 px, principal point at the image centre (320, 240), 30 fps.
constexpr int kTsukubaWidth = 640;
constexpr int kTsukubaHeight = 480;
constexpr double kTsukubaFocalPx = 615.0;
constexpr double kTsukubaFps = 30.0;

inline StereoRig TsukubaRig() {
  StereoRig rig;
  rig.f = kTsukubaFocalPx;
  rig.cu = 0.5 * kTsukubaWidth;
  rig.cv = 0.5 * kTsukubaHeight;
  rig.baseline = kTsukubaBaselineM;
  return rig;
}

// Returns left-camera world_from_cam poses in the KITTI convention (first frame identity).
Trajectory ReadTsukubaCameraTrack(const std::string& path);
// Inverse of ReadTsukubaCameraTrack for left-camera poses (used by the synthetic world's Tsukuba writer).
void WriteTsukubaCameraTrack(const std::string& path, const Trajectory& left_world_from_cam);

}  // namespace cforb
