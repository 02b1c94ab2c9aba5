// Rectification from a calibration: markers rendered by the synthetic world, written unrectified (distorted,
// rotated raw cameras) and rectified back by the EuRoC reader, land on their ideal rectified projections; raw
// pixel coordinates map exactly for both distortion models; the pose conversions are each other's inverse.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include "cforb/io/error.h"
#include "cforb/io/raw_datasets.h"
#include "cforb/io/rectification.h"
#include "cforb/synth/euroc_layout.h"
#include "cforb/synth/synthetic_world.h"
#include "solvers/stereo_rig.h"
#include "tests/testing/marker_centroid.h"
#include "tests/testing/test_data.h"

namespace cforb {
namespace {

TEST(Rectification, SyntheticMarkersLandOnTheirIdealRectifiedProjections) {
  const int frame = 1;
  SynthOptions options;
  options.preset = SynthPreset::kIndoor;
  options.frames = frame + 1;
  options.noise_sigma = 0.0;
  const SyntheticWorld plain(options);
  const Eigen::Isometry3d world_from_rendered = plain.GroundTruth()[frame];
  // Points in the rendered left camera (as tests/synth/geometry_test.cc), spread towards the image corners where
  // the distortion is strongest.
  const std::vector<Eigen::Vector3d> points = {{-0.30, 0.10, 1.0}, {0.25, -0.15, 1.2}, {0.0, 0.2, 0.9},
                                               {0.35, 0.25, 1.3}, {-0.2, -0.25, 1.1}, {0.1, 0.0, 1.4},
                                               {-0.40, -0.22, 1.2}, {0.38, -0.24, 1.25}};
  const double radius_px = 5.0;
  SynthOptions bright = options, dark = options;
  for (const Eigen::Vector3d& p : points) {
    SynthMarker marker;
    marker.center_in_world = world_from_rendered * p;
    marker.normal_in_world = world_from_rendered.translation() - marker.center_in_world;
    marker.radius = radius_px * p.z() / plain.Calibration().rig.f;
    marker.intensity = 255.0;
    bright.markers.push_back(marker);
    marker.intensity = 0.0;
    dark.markers.push_back(marker);
  }
  const EurocLayoutOptions layout;  // unrectified: distortion, rotated raw cameras, focal x1.1
  const std::string bright_root = testing::MakeTempDir("rect_bright");
  const std::string dark_root = testing::MakeTempDir("rect_dark");
  WriteEurocLayout(SyntheticWorld(bright), bright_root, layout);
  WriteEurocLayout(SyntheticWorld(dark), dark_root, layout);
  const StereoFrame b = OpenEurocSequence(bright_root)->LoadFrame(frame);
  const StereoFrame d = OpenEurocSequence(dark_root)->LoadFrame(frame);

  const StereoRectifier rectifier(EurocLayoutCalibration(plain, layout));
  const StereoRig rig = rectifier.Rectified().rig;
  const Eigen::Matrix3d rect_from_rendered = rectifier.RectFromRawLeft() * RenderedFromRawLeft(layout).transpose();
  double max_left = 0.0, max_right = 0.0, max_row = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d x = rect_from_rendered * p;
    double uv_left[2], uv_right[2];
    ProjectStereo(rig, x.data(), uv_left, uv_right);
    const testing::MarkerCentroid left = testing::FindMarker(b.left, d.left, uv_left[0], uv_left[1], 12);
    const testing::MarkerCentroid right = testing::FindMarker(b.right, d.right, uv_right[0], uv_right[1], 12);
    ASSERT_GT(left.area, 50.0) << "marker not visible in the rectified left image: " << p.transpose();
    ASSERT_GT(right.area, 50.0) << "marker not visible in the rectified right image: " << p.transpose();
    max_left = std::max(max_left, std::hypot(left.u - uv_left[0], left.v - uv_left[1]));
    max_right = std::max(max_right, std::hypot(right.u - uv_right[0], right.v - uv_right[1]));
    max_row = std::max(max_row, std::fabs(left.v - right.v));
  }
  std::printf("rectified marker errors: left %.4f right %.4f row %.4f px (rectified f %.2f, baseline %.5f m)\n",
              max_left, max_right, max_row, rig.f, rig.baseline);
  EXPECT_LT(max_left, 0.1);
  EXPECT_LT(max_right, 0.1);
  EXPECT_LT(max_row, 0.1);
}

RawStereoCalibration EurocLikeRig(DistortionModel model) {
  RawStereoCalibration raw;
  raw.left = {458.654, 457.296, 367.215, 248.375, model, {}, 752, 480};
  raw.right = {457.587, 456.134, 379.999, 255.238, model, {}, 752, 480};
  if (model == DistortionModel::kRadialTangential) {
    raw.left.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
    raw.right.distortion = {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05};
  } else {
    raw.left.distortion = {-0.01, 0.02, -0.005, 0.001};
    raw.right.distortion = {-0.012, 0.018, -0.004, 0.0012};
  }
  raw.right_from_left.linear() = Eigen::AngleAxisd(0.015, Eigen::Vector3d(0.9, 0.3, 0.1).normalized()).toRotationMatrix();
  raw.right_from_left.translation() = Eigen::Vector3d(-0.110074, 0.000399, -0.000853);
  return raw;
}

// Raw pixels of 3-D points (cv::projectPoints / cv::fisheye::projectPoints) rectify to where the rectified rig
// projects the points turned by rect_from_raw, with equal rows.
double MaxPointError(DistortionModel model) {
  const RawStereoCalibration raw = EurocLikeRig(model);
  const StereoRectifier rectifier(raw);
  std::vector<cv::Point3d> in_left;
  for (double x : {-1.2, -0.4, 0.3, 1.0}) {
    for (double y : {-0.6, 0.0, 0.5}) in_left.emplace_back(x, y, 2.5 + 0.3 * x);
  }
  const Eigen::Matrix3d r = raw.right_from_left.linear();
  const Eigen::Vector3d t = raw.right_from_left.translation();
  cv::Mat rvec_right;
  cv::Rodrigues(cv::Matx33d(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)), rvec_right);
  const cv::Vec3d tvec_right(t.x(), t.y(), t.z());
  std::vector<cv::Point2d> raw_left, raw_right;
  if (model == DistortionModel::kEquidistant) {
    cv::fisheye::projectPoints(in_left, raw_left, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), raw.left.K(), raw.left.distortion);
    cv::fisheye::projectPoints(in_left, raw_right, rvec_right, tvec_right, raw.right.K(), raw.right.distortion);
  } else {
    cv::projectPoints(in_left, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), raw.left.K(), raw.left.distortion, raw_left);
    cv::projectPoints(in_left, rvec_right, tvec_right, raw.right.K(), raw.right.distortion, raw_right);
  }
  const std::vector<cv::Point2d> left = rectifier.RectifyPoints(raw_left, false);
  const std::vector<cv::Point2d> right = rectifier.RectifyPoints(raw_right, true);
  double max_error = 0.0;
  for (size_t i = 0; i < in_left.size(); ++i) {
    const Eigen::Vector3d x = rectifier.RectFromRawLeft() * Eigen::Vector3d(in_left[i].x, in_left[i].y, in_left[i].z);
    double uv_left[2], uv_right[2];
    ProjectStereo(rectifier.Rectified().rig, x.data(), uv_left, uv_right);
    max_error = std::max({max_error, std::hypot(left[i].x - uv_left[0], left[i].y - uv_left[1]),
                          std::hypot(right[i].x - uv_right[0], right[i].y - uv_right[1]),
                          std::fabs(left[i].y - right[i].y)});
  }
  return max_error;
}

TEST(Rectification, RawPixelsMapToTheIdealRectifiedProjection) {
  const double radtan = MaxPointError(DistortionModel::kRadialTangential);
  const double fisheye = MaxPointError(DistortionModel::kEquidistant);
  std::printf("max point error: radial-tangential %.3g px, equidistant %.3g px\n", radtan, fisheye);
  EXPECT_LT(radtan, 1e-6);
  EXPECT_LT(fisheye, 1e-3);
}

TEST(Rectification, ARectifiedRigIsLeftAlone) {
  RawStereoCalibration raw;
  raw.left = {500.0, 500.0, 320.0, 240.0, DistortionModel::kRadialTangential, {}, 640, 480};
  raw.right = raw.left;
  raw.right_from_left.translation() = Eigen::Vector3d(-0.2, 0.0, 0.0);
  const StereoRectifier rectifier(raw);
  EXPECT_NEAR(rectifier.Rectified().rig.f, 500.0, 1e-9);
  EXPECT_NEAR(rectifier.Rectified().rig.cu, 320.0, 1e-9);
  EXPECT_NEAR(rectifier.Rectified().rig.cv, 240.0, 1e-9);
  EXPECT_NEAR(rectifier.Rectified().rig.baseline, 0.2, 1e-12);
  EXPECT_TRUE(rectifier.RectFromRawLeft().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  cv::Mat image(480, 640, CV_8UC1), left, right;
  cv::randu(image, 0, 256);
  rectifier.Rectify(image, image, &left, &right);
  EXPECT_EQ(cv::norm(left, image, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(right, image, cv::NORM_INF), 0.0);
}

TEST(Rectification, RigsCforbCannotUseAreOneLineErrors) {
  RawStereoCalibration raw = EurocLikeRig(DistortionModel::kRadialTangential);
  const auto error = [](const RawStereoCalibration& r) -> std::string {
    try {
      StereoRectifier rectifier(r, {}, "rig.yaml");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  RawStereoCalibration swapped = raw;
  swapped.right_from_left.translation().x() = 0.11;
  EXPECT_NE(error(swapped).find("rig.yaml: the right camera is on the left side"), std::string::npos) << error(swapped);
  RawStereoCalibration vertical = raw;
  vertical.right_from_left.translation() = Eigen::Vector3d(0.0, -0.1, 0.0);
  EXPECT_NE(error(vertical).find("vertical stereo is not supported"), std::string::npos) << error(vertical);
  RawStereoCalibration same = raw;
  same.right_from_left.translation() = Eigen::Vector3d::Zero();
  EXPECT_NE(error(same).find("rig.yaml: stereo baseline must be at least 1 mm"), std::string::npos) << error(same);
  RawStereoCalibration sizes = raw;
  sizes.right.width = 640;
  EXPECT_NE(error(sizes).find("left and right image sizes differ (752x480 vs 640x480)"), std::string::npos);
  RawStereoCalibration mixed = raw;
  mixed.left.model = DistortionModel::kEquidistant;
  EXPECT_NE(error(mixed).find("rig.yaml: left and right distortion models differ"), std::string::npos) << error(mixed);
  RawStereoCalibration fisheye = EurocLikeRig(DistortionModel::kEquidistant);
  fisheye.left.distortion.push_back(0.0);
  EXPECT_NE(error(fisheye).find("rig.yaml: left camera: equidistant distortion needs 4 coefficients, got 5"),
            std::string::npos)
      << error(fisheye);
}

TEST(Rectification, PoseConversionsAreInverses) {
  const Eigen::Matrix3d rect_from_raw = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, 1.0, -0.2).normalized()).toRotationMatrix();
  Trajectory raw;
  for (int i = 0; i < 5; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d(0.1, 1.0, 0.2).normalized()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(0.3 * i, -0.05 * i, 1.0 + i);
    raw.push_back(pose);
  }
  const Trajectory rect = RawToRectifiedPoses(raw, rect_from_raw);
  EXPECT_TRUE(rect[0].isApprox(Eigen::Isometry3d::Identity(), 1e-12));
  // The rectified camera's motion is the raw one seen in a turned frame: same angle, same distance.
  const Eigen::Isometry3d raw_motion = raw[0].inverse() * raw[4];
  EXPECT_NEAR(Eigen::AngleAxisd(rect[4].linear()).angle(), Eigen::AngleAxisd(raw_motion.linear()).angle(), 1e-12);
  EXPECT_NEAR(rect[4].translation().norm(), raw_motion.translation().norm(), 1e-12);
  const Trajectory back = RectifiedToRawPoses(rect, rect_from_raw);
  for (int i = 0; i < 5; ++i) {
    EXPECT_LT((back[i].matrix() - (raw[0].inverse() * raw[i]).matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

}  // namespace
}  // namespace cforb
