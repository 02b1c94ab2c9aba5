#include "cforb/io/rectification.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "cforb/io/error.h"

namespace cforb {
namespace {

// Calibration files print rotations with 6 to 17 digits; anything further from a rotation is not one.
constexpr double kRotationTolerance = 1e-4;
constexpr double kMinBaselineM = 1e-3;

std::string Num(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

void CheckCamera(const CameraIntrinsics& camera, const std::string& side, const std::string& source) {
  const auto fail = [&](const std::string& what) { ThrowInputError(source, 0, side + " camera: " + what); };
  if (!(camera.fx > 0.0) || !(camera.fy > 0.0) || !std::isfinite(camera.fx) || !std::isfinite(camera.fy)) {
    fail("focal length must be positive, got fx " + Num(camera.fx) + " fy " + Num(camera.fy));
  }
  if (!std::isfinite(camera.cx) || !std::isfinite(camera.cy)) fail("principal point must be finite");
  if (camera.width <= 0 || camera.height <= 0) {
    fail("image size must be positive, got " + std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  for (double d : camera.distortion) {
    if (!std::isfinite(d)) fail("distortion coefficients must be finite");
  }
  const size_t n = camera.distortion.size();
  if (camera.model == DistortionModel::kRadialTangential && n != 0 && n != 4 && n != 5 && n != 8) {
    fail("radial-tangential distortion needs 4, 5 or 8 coefficients, got " + std::to_string(n));
  }
  if (camera.model == DistortionModel::kEquidistant && n != 4) {
    fail("equidistant distortion needs 4 coefficients, got " + std::to_string(n));
  }
}

cv::Mat DistortionMat(const CameraIntrinsics& camera) {
  if (camera.distortion.empty()) return cv::Mat::zeros(1, camera.model == DistortionModel::kEquidistant ? 4 : 5, CV_64F);
  return cv::Mat(camera.distortion, true).reshape(1, 1);
}

Eigen::Matrix3d ToEigen(const cv::Mat& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = m.at<double>(r, c);
  }
  return out;
}

}  // namespace

void RawStereoCalibration::Check(const std::string& source) const {
  CheckCamera(left, "left", source);
  CheckCamera(right, "right", source);
  if (left.width != right.width || left.height != right.height) {
    ThrowInputError(source, 0,
                    "left and right image sizes differ (" + std::to_string(left.width) + "x" +
                        std::to_string(left.height) + " vs " + std::to_string(right.width) + "x" +
                        std::to_string(right.height) + ")");
  }
  if (left.model != right.model) ThrowInputError(source, 0, "left and right distortion models differ");
  const Eigen::Matrix3d r = right_from_left.linear();
  if (!r.allFinite() || !right_from_left.translation().allFinite() ||
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > kRotationTolerance ||
      r.determinant() < 0.0) {
    ThrowInputError(source, 0, "right_from_left rotation is not a rotation matrix");
  }
  if (right_from_left.translation().norm() < kMinBaselineM) {
    ThrowInputError(source, 0,
                    "stereo baseline must be at least 1 mm, got " + Num(right_from_left.translation().norm()) + " m");
  }
}

void RectificationOptions::Check() const {
  if (!(alpha >= 0.0 && alpha <= 1.0)) throw std::invalid_argument("RectificationOptions: alpha must be in [0, 1]");
}

StereoRectifier::StereoRectifier(const RawStereoCalibration& calibration, const RectificationOptions& options,
                                 const std::string& source)
    : raw_(calibration) {
  options.Check();
  raw_.Check(source);
  const cv::Size size(raw_.left.width, raw_.left.height);
  const cv::Mat k1(raw_.left.K()), k2(raw_.right.K());
  const cv::Mat d1 = DistortionMat(raw_.left), d2 = DistortionMat(raw_.right);
  // Re-orthonormalised: files print rotations with few digits, OpenCV's Rodrigues wants an exact one.
  const Eigen::Matrix3d rotation = Eigen::Quaterniond(raw_.right_from_left.linear()).normalized().toRotationMatrix();
  cv::Mat r(3, 3, CV_64F), t(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r.at<double>(i, j) = rotation(i, j);
    t.at<double>(i) = raw_.right_from_left.translation()(i);
  }
  cv::Mat r1, r2, p1, p2, q;
  if (raw_.left.model == DistortionModel::kEquidistant) {
    cv::fisheye::stereoRectify(k1, d1, k2, d2, size, r, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, size,
                               options.alpha);
    cv::fisheye::initUndistortRectifyMap(k1, d1, r1, p1, size, CV_32FC1, left_map_x_, left_map_y_);
    cv::fisheye::initUndistortRectifyMap(k2, d2, r2, p2, size, CV_32FC1, right_map_x_, right_map_y_);
  } else {
    cv::stereoRectify(k1, d1, k2, d2, size, r, t, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, options.alpha, size);
    cv::initUndistortRectifyMap(k1, d1, r1, p1, size, CV_32FC1, left_map_x_, left_map_y_);
    cv::initUndistortRectifyMap(k2, d2, r2, p2, size, CV_32FC1, right_map_x_, right_map_y_);
  }
  // Fixed-point tables (CV_16SC2 + CV_16UC1): cv::remap's bilinear path works in 1/32 px steps either way, so the
  // images are the same, but it no longer converts the float tables on every frame.
  cv::convertMaps(left_map_x_.clone(), left_map_y_.clone(), left_map_x_, left_map_y_, CV_16SC2);
  cv::convertMaps(right_map_x_.clone(), right_map_y_.clone(), right_map_x_, right_map_y_, CV_16SC2);
  // A vertical rig would be rectified along the rows' normal (P2(1,3) != 0); the estimator needs equal rows.
  if (std::abs(p2.at<double>(1, 3)) > std::abs(p2.at<double>(0, 3))) {
    ThrowInputError(source, 0, "the right camera is above or below the left one: vertical stereo is not supported");
  }
  rectified_.rig.f = p1.at<double>(0, 0);
  rectified_.rig.cu = p1.at<double>(0, 2);
  rectified_.rig.cv = p1.at<double>(1, 2);
  rectified_.rig.baseline = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
  rectified_.width = size.width;
  rectified_.height = size.height;
  if (!(rectified_.rig.baseline > 0.0)) {
    ThrowInputError(source, 0,
                    "the right camera is on the left side (rectified baseline " + Num(rectified_.rig.baseline) +
                        " m): swap the cameras");
  }
  r1_ = r1;
  r2_ = r2;
  p1_ = p1;
  p2_ = p2;
  rect_from_raw_left_ = ToEigen(r1);
  rect_from_raw_right_ = ToEigen(r2);
}

void StereoRectifier::Rectify(const cv::Mat& raw_left, const cv::Mat& raw_right, cv::Mat* left,
                              cv::Mat* right) const {
  cv::remap(raw_left, *left, left_map_x_, left_map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::remap(raw_right, *right, right_map_x_, right_map_y_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
}

std::vector<cv::Point2d> StereoRectifier::RectifyPoints(const std::vector<cv::Point2d>& raw_pixels, bool right) const {
  const CameraIntrinsics& camera = right ? raw_.right : raw_.left;
  std::vector<cv::Point2d> out;
  if (raw_pixels.empty()) return out;
  const cv::Mat k(camera.K());
  // Iterated to convergence: the default 5 iterations of cv::undistortPoints leave ~0.1 px near the corners.
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12);
  if (camera.model == DistortionModel::kEquidistant) {
    cv::fisheye::undistortPoints(raw_pixels, out, k, DistortionMat(camera), right ? r2_ : r1_, right ? p2_ : p1_);
  } else {
    cv::undistortPoints(raw_pixels, out, k, DistortionMat(camera), right ? r2_ : r1_, right ? p2_ : p1_, criteria);
  }
  return out;
}

Trajectory RawToRectifiedPoses(const Trajectory& world_from_raw, const Eigen::Matrix3d& rect_from_raw) {
  Eigen::Isometry3d raw_from_rect = Eigen::Isometry3d::Identity();
  raw_from_rect.linear() = rect_from_raw.transpose();
  Trajectory poses;
  if (world_from_raw.empty()) return poses;
  const Eigen::Isometry3d rect0_from_world = (world_from_raw.front() * raw_from_rect).inverse();
  for (const auto& pose : world_from_raw) poses.push_back(rect0_from_world * pose * raw_from_rect);
  return poses;
}

Trajectory RectifiedToRawPoses(const Trajectory& world_from_rect, const Eigen::Matrix3d& rect_from_raw) {
  return RawToRectifiedPoses(world_from_rect, rect_from_raw.transpose());
}

}  // namespace cforb
