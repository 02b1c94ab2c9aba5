#pragma once
// New Tsukuba Stereo Dataset ground truth: groundtruth/camera_track.txt, one "X,Y,Z,A,B,C" line per frame,
// position in cm of the middle of the 10 cm baseline, Euler angles in degrees (convention in docs/datasets.md).
#include <string>

#include "cforb/io/trajectory_io.h"

namespace cforb {

constexpr double kTsukubaBaselineM = 0.10;

// Returns left-camera world_from_cam poses in the KITTI convention (first frame identity).
Trajectory ReadTsukubaCameraTrack(const std::string& path);
// Inverse of ReadTsukubaCameraTrack for left-camera poses (used by the synthetic world's Tsukuba writer).
void WriteTsukubaCameraTrack(const std::string& path, const Trajectory& left_world_from_cam);

}  // namespace cforb
