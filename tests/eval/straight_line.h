#pragma once
// A drive straight along +z, `step_m` metres per frame: segment lengths and last frames follow by hand.
#include "cforb/io/trajectory_io.h"

namespace cforb::testing {

inline Trajectory StraightLine(int n, double step_m) {
  Trajectory poses;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation().z() = step_m * i;
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace cforb::testing
