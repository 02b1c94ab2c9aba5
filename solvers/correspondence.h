#pragma once
// What the frontend hands the solvers: one circularly matched feature between the previous and current stereo
// pairs. Plain Eigen, no OpenCV, so any frontend can fill it.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace cforb {

struct StereoCorrespondence {
  Eigen::Vector3d point_in_prev = Eigen::Vector3d::Zero();  // triangulated in the previous left camera, metres
  Eigen::Vector2d left_in_cur = Eigen::Vector2d::Zero();    // observed (u, v) in the current left image
  Eigen::Vector2d right_in_cur = Eigen::Vector2d::Zero();   // observed (u, v) in the current right image
  Eigen::Vector2d left_in_prev = Eigen::Vector2d::Zero();   // the previous observations point_in_prev came from
  Eigen::Vector2d right_in_prev = Eigen::Vector2d::Zero();
  int64_t track_id = -1;  // stable while the feature is matched in consecutive frames (sliding window)
};

using Correspondences = std::vector<StereoCorrespondence>;

}  // namespace cforb
