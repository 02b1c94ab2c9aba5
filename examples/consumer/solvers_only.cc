// The solvers without OpenCV: another frontend's correspondences in, cur_from_prev out.
#include <cstdio>

#include "solvers/ceres_ransac.h"

int main() {
  const cforb::StereoRig rig{718.856, 607.1928, 185.2157, 0.537};
  cforb::Correspondences correspondences;
  for (int i = 0; i < 50; ++i) {
    cforb::StereoCorrespondence c;
    c.point_in_prev = Eigen::Vector3d(-5.0 + 0.2 * i, -1.0 + 0.04 * (i % 7), 8.0 + 0.5 * (i % 11));
    const Eigen::Vector3d point_in_cur = c.point_in_prev - Eigen::Vector3d(0, 0, 1);  // 1 m forward
    cforb::ProjectStereo(rig, point_in_cur.data(), c.left_in_cur.data(), c.right_in_cur.data());
    correspondences.push_back(c);
  }
  cforb::CeresRansac solver(cforb::CeresRansacOptions{});
  const cforb::PoseSolverResult result = solver.Solve(rig, correspondences);
  std::printf("success %d, translation z %.4f m\n", result.success, result.cur_from_prev.translation().z());
  return result.success ? 0 : 1;
}
