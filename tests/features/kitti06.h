#pragma once
// KITTI 06 frames for the feature tests, read straight from the shared data (images with cv::imread, the rig from
// calib.txt's P0/P1, the ground truth from poses/06.txt), so these tests depend on no other module.
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "solvers/stereo_rig.h"

namespace cforb::testing {

inline std::string Kitti06Dir(const std::string& root) { return root + "/kitti/sequences/06"; }

// f, cu, cv from P0; baseline = -P1[0][3] / P1[0][0] (data README).
inline StereoRig Kitti06Rig(const std::string& root) {
  std::ifstream in(Kitti06Dir(root) + "/calib.txt");
  std::string line;
  double p0[12] = {}, p1[12] = {};
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string label;
    s >> label;
    double* target = label == "P0:" ? p0 : label == "P1:" ? p1 : nullptr;
    for (int i = 0; target != nullptr && i < 12; ++i) s >> target[i];
  }
  StereoRig rig;
  rig.f = p0[0];
  rig.cu = p0[2];
  rig.cv = p0[6];
  rig.baseline = p1[0] != 0.0 ? -p1[3] / p1[0] : 0.0;
  return rig;
}

inline void LoadKitti06Frame(const std::string& root, int index, cv::Mat* left, cv::Mat* right) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", index);
  *left = cv::imread(Kitti06Dir(root) + "/image_0/" + name, cv::IMREAD_GRAYSCALE);
  *right = cv::imread(Kitti06Dir(root) + "/image_1/" + name, cv::IMREAD_GRAYSCALE);
}

// world_from_cam of the left camera, one per frame.
inline std::vector<Eigen::Isometry3d> Kitti06Poses(const std::string& root) {
  std::ifstream in(root + "/kitti/poses/06.txt");
  std::vector<Eigen::Isometry3d> poses;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    Eigen::Matrix<double, 3, 4, Eigen::RowMajor> m;
    for (int i = 0; i < 12; ++i) s >> m.data()[i];
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.matrix().topRows<3>() = m;
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace cforb::testing
