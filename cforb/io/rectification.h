#pragma once
// Raw (unrectified) stereo cameras and their rectification: the calibration a user's rig or EuRoC gives (K,
// distortion, right_from_left), turned once into a rectified StereoRig plus remap tables applied to every frame.
//
// Convention (docs/datasets.md): CFORB estimates and reports poses of the RECTIFIED left camera. It shares its
// centre with the raw left camera and differs from it by the rotation rect_from_raw_left (R1 of
// cv::stereoRectify); ground truth given for the raw camera is converted with RawToRectifiedPoses().
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "cforb/io/stereo_sequence.h"
#include "cforb/io/trajectory_io.h"

namespace cforb {

enum class DistortionModel {
  kRadialTangential,  // OpenCV's k1 k2 p1 p2 [k3 [k4 k5 k6]]: 4, 5 or 8 coefficients (EuRoC, Kalibr "radtan")
  kEquidistant,       // OpenCV fisheye / Kalibr "equidistant": k1 k2 k3 k4
};

struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
  DistortionModel model = DistortionModel::kRadialTangential;
  std::vector<double> distortion;  // may be empty for radial-tangential (no distortion)
  int width = 0, height = 0;

  cv::Matx33d K() const { return cv::Matx33d(fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0); }
};

struct RawStereoCalibration {
  CameraIntrinsics left;
  CameraIntrinsics right;
  Eigen::Isometry3d right_from_left = Eigen::Isometry3d::Identity();  // X_right = right_from_left * X_left

  // Throws InputError naming `source` for the first problem: focal length or size not positive, principal point
  // not finite, a distortion count the model does not have, left and right sizes or models that differ, a
  // right_from_left whose rotation is not one, or a baseline shorter than 1 mm.
  void Check(const std::string& source) const;
};

struct RectificationOptions {
  // cv::stereoRectify's alpha (fisheye: balance): 0 keeps only pixels valid in both images (no black borders),
  // 1 keeps every raw pixel. The rectified image has the raw size.
  double alpha = 0.0;
  void Check() const;  // std::invalid_argument unless 0 <= alpha <= 1
};

class StereoRectifier {
 public:
  // Computes the rectification once (cv::stereoRectify or cv::fisheye::stereoRectify, then
  // cv::initUndistortRectifyMap). Throws InputError naming `source` (the calibration file) when `calibration`
  // fails Check() or describes a rig CFORB cannot use (vertical, or the right camera on the left).
  StereoRectifier(const RawStereoCalibration& calibration, const RectificationOptions& options = {},
                  const std::string& source = "calibration");

  const RawStereoCalibration& Raw() const { return raw_; }
  // The rectified rig (f, cu, cv of P1, baseline -P2(0,3)/P2(0,0)) and the image size.
  const StereoCalibration& Rectified() const { return rectified_; }
  const Eigen::Matrix3d& RectFromRawLeft() const { return rect_from_raw_left_; }
  const Eigen::Matrix3d& RectFromRawRight() const { return rect_from_raw_right_; }

  // Remaps one raw pair (CV_8UC1, the raw size) with bilinear interpolation.
  void Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right, cv::Mat* left, cv::Mat* right) const;
  // Where raw pixels of the left (right) camera land in the rectified image: cv::undistortPoints (fisheye:
  // cv::fisheye::undistortPoints) with R1, P1 (R2, P2). For keypoints found in raw images, and for the tests.
  std::vector<cv::Point2d> RectifyPoints(const std::vector<cv::Point2d>& raw_pixels, bool right) const;

 private:
  RawStereoCalibration raw_;
  StereoCalibration rectified_;
  Eigen::Matrix3d rect_from_raw_left_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rect_from_raw_right_ = Eigen::Matrix3d::Identity();
  cv::Mat left_map_x_, left_map_y_, right_map_x_, right_map_y_;
  cv::Mat r1_, r2_, p1_, p2_;
};

// world_from_raw poses (any world) -> world_from_rect with the first rectified pose the identity:
// world_from_rect_i = world_from_raw_i * raw_from_rect, rebased to frame 0.
Trajectory RawToRectifiedPoses(const Trajectory& world_from_raw, const Eigen::Matrix3d& rect_from_raw);
// The inverse, for a user who wants the estimate in the raw camera (first raw pose the identity).
Trajectory RectifiedToRawPoses(const Trajectory& world_from_rect, const Eigen::Matrix3d& rect_from_raw);

}  // namespace cforb
