#pragma once
// A tiny hand-made EuRoC ASL folder (64x48 noise images, a known rig and T_BS) for the reader tests: every
// file can be replaced or broken by the test before opening it.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cforb/io/calibration_file.h"
#include "cforb/io/text_file.h"

namespace cforb::testing {

struct TinyEuroc {
  CameraIntrinsics camera;
  Eigen::Isometry3d body_from_cam0 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d right_from_left = Eigen::Isometry3d::Identity();
  std::vector<int64_t> left_ns, right_ns;

  TinyEuroc() {
    camera.fx = 60.0;
    camera.fy = 61.0;
    camera.cx = 32.5;
    camera.cy = 23.5;
    camera.distortion = {-0.1, 0.01, 1e-4, -1e-4};
    camera.width = 64;
    camera.height = 48;
    Eigen::Matrix3d r;
    r << 0, 0, 1, -1, 0, 0, 0, -1, 0;  // camera z = body x (EuRoC-like), then a small extra turn
    body_from_cam0.linear() = r * Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
    body_from_cam0.translation() = Eigen::Vector3d(0.05, -0.02, 0.01);
    right_from_left.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.3, -0.4, 1.0).normalized()).toRotationMatrix();
    right_from_left.translation() = Eigen::Vector3d(-0.11, 0.001, -0.002);
    for (int i = 0; i < 12; ++i) left_ns.push_back(1403636579763555584LL + 50000000LL * i);
    right_ns = left_ns;
  }
};

inline void WriteTinyImage(const std::string& path, int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC1);
  cv::RNG rng(static_cast<uint64_t>(seed) + 1);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::imwrite(path, image);
}

inline void WriteCameraFolder(const std::filesystem::path& folder, const EurocCamera& camera,
                              const std::vector<int64_t>& stamps) {
  std::filesystem::create_directories(folder / "data");
  WriteEurocSensorYaml((folder / "sensor.yaml").string(), camera, "tiny test camera");
  std::string csv = "#timestamp [ns],filename\n";
  for (size_t i = 0; i < stamps.size(); ++i) {
    const std::string name = std::to_string(stamps[i]) + ".png";
    WriteTinyImage((folder / "data" / name).string(), camera.intrinsics.width, camera.intrinsics.height,
                   static_cast<int>(i));
    csv += std::to_string(stamps[i]) + "," + name + "\n";
  }
  io_internal::WriteTextFile((folder / "data.csv").string(), csv);
}

// ROOT/mav0/cam0, cam1 (no ground truth).
inline void WriteTinyEuroc(const std::string& root, const TinyEuroc& tiny) {
  const std::filesystem::path mav0 = std::filesystem::path(root) / "mav0";
  WriteCameraFolder(mav0 / "cam0", EurocCamera{tiny.camera, tiny.body_from_cam0}, tiny.left_ns);
  CameraIntrinsics right = tiny.camera;
  right.fx = 59.0;
  right.cx = 31.5;
  right.distortion = {-0.09, 0.012, -1e-4, 2e-4};
  WriteCameraFolder(mav0 / "cam1", EurocCamera{right, tiny.body_from_cam0 * tiny.right_from_left.inverse()},
                    tiny.right_ns);
}

// An error message is one line naming `file` and saying `what`.
inline void ExpectOneLine(const std::string& message, const std::string& file, const std::string& what) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_NE(message.find(file), std::string::npos) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

}  // namespace cforb::testing
