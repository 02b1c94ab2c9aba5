#pragma once
// The synthetic world written UNRECTIFIED in the EuRoC ASL layout: each rendered (rectified, pinhole) image is
// warped into a raw camera that has its own intrinsics, radial-tangential distortion and a small rotation
// against the rendered camera, and written with the calibration (sensor.yaml) and body ground truth that
// describe those raw cameras. Reading it back through OpenEurocSequence must undo all of it (tests/io).
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cforb/io/calibration_file.h"
#include "cforb/io/rectification.h"
#include "cforb/synth/synthetic_world.h"

namespace cforb {

struct EurocLayoutOptions {
  // false: write the rendered images untouched, with a distortion-free calibration equal to the world's
  // rectified rig (the "same sequence written rectified" of the end-to-end comparison).
  bool unrectified = true;
  // Raw focal length = world focal length * focal_scale: > 1 narrows the raw view so that, after distortion and
  // rotation, every raw pixel still looks into the rendered image.
  double focal_scale = 1.1;
  std::vector<double> left_distortion = {-0.12, 0.05, 3e-4, -2e-4};   // k1 k2 p1 p2
  std::vector<double> right_distortion = {-0.10, 0.04, -2e-4, 3e-4};
  // Orientation of each raw camera in its rendered camera (rotation vector, degrees): rendered_from_raw.
  Eigen::Vector3d left_rotation_deg = Eigen::Vector3d(0.4, -0.3, 0.25);
  Eigen::Vector3d right_rotation_deg = Eigen::Vector3d(-0.35, 0.5, -0.2);
  // cam0's T_BS (body_from_cam0); EuRoC-like: body x forward, z up.
  Eigen::Isometry3d body_from_cam0 = DefaultBodyFromCam0();
  int64_t first_timestamp_ns = 1400000000000000000;  // frames at the world's 10 Hz from here
  // Ground truth: body poses every step from first frame + start_offset to the last frame - end_offset,
  // interpolated between the frames (linear position, slerp rotation of the body).
  int64_t ground_truth_step_ns = 5000000;  // 200 Hz
  int64_t ground_truth_start_offset_ns = 0;
  int64_t ground_truth_end_offset_ns = 0;

  static Eigen::Isometry3d DefaultBodyFromCam0();
  void Check() const;  // std::invalid_argument naming the field
};

// The raw calibration the writer uses (cam0 = left), exactly as written into the two sensor.yaml files.
RawStereoCalibration EurocLayoutCalibration(const SyntheticWorld& world, const EurocLayoutOptions& options);
// rendered_from_raw of the left (right) camera.
Eigen::Matrix3d RenderedFromRawLeft(const EurocLayoutOptions& options);
Eigen::Matrix3d RenderedFromRawRight(const EurocLayoutOptions& options);

// ROOT/mav0/cam{0,1}/{data/<ns>.png, data.csv, sensor.yaml}, ROOT/mav0/state_groundtruth_estimate0/data.csv.
// Throws InputError naming the path when a folder or file cannot be written.
void WriteEurocLayout(const SyntheticWorld& world, const std::string& root, const EurocLayoutOptions& options = {});

}  // namespace cforb
