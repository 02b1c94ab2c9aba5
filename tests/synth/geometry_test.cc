// The images obey the calibration: discs at known 3-D points, rendered by the same ray caster as the world,
// have their intensity centroids where ProjectStereo puts the points, in the left and the right image.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "cforb/synth/synthetic_world.h"
#include "solvers/stereo_rig.h"
#include "tests/testing/marker_centroid.h"

namespace cforb {
namespace {

struct Errors {
  double max_left = 0.0, max_right = 0.0, max_row = 0.0;
};

// `right_cu_offset` renders the right image with its principal point moved; the expected right position moves too.
Errors CheckMarkers(SynthPreset preset, int frame, const std::vector<Eigen::Vector3d>& points_in_cam,
                    double right_cu_offset = 0.0) {
  SynthOptions options;
  options.preset = preset;
  options.right_cu_offset_px = right_cu_offset;
  options.frames = frame + 1;
  options.noise_sigma = 0.0;
  const SyntheticWorld plain(options);
  const Eigen::Isometry3d world_from_cam = plain.GroundTruth()[frame];
  const StereoRig rig = plain.Calibration().rig;
  const double radius_px = 5.0;
  SynthOptions bright = options, dark = options;
  for (const Eigen::Vector3d& p : points_in_cam) {
    SynthMarker marker;
    marker.center_in_world = world_from_cam * p;
    marker.normal_in_world = world_from_cam.translation() - marker.center_in_world;  // faces the left camera
    marker.radius = radius_px * p.z() / rig.f;
    marker.intensity = 255.0;
    bright.markers.push_back(marker);
    marker.intensity = 0.0;
    dark.markers.push_back(marker);
  }
  cv::Mat bright_left, bright_right, dark_left, dark_right;
  SyntheticWorld(bright).Render(frame, &bright_left, &bright_right);
  SyntheticWorld(dark).Render(frame, &dark_left, &dark_right);
  Errors errors;
  for (const Eigen::Vector3d& p : points_in_cam) {
    double uv_left[2], uv_right[2];
    ProjectStereo(rig, p.data(), uv_left, uv_right);
    uv_right[0] += right_cu_offset;
    const testing::MarkerCentroid left = testing::FindMarker(bright_left, dark_left, uv_left[0], uv_left[1], 10);
    const testing::MarkerCentroid right = testing::FindMarker(bright_right, dark_right, uv_right[0], uv_right[1], 10);
    // Found and unoccluded: a disc facing the camera at angle alpha off the optical axis covers
    // pi r^2 / cos(alpha) pixels (solid angle pi rho^2 / D^2, f^2 / cos^3(alpha) pixels per steradian).
    const double area = M_PI * radius_px * radius_px * p.norm() / p.z();
    EXPECT_NEAR(left.area, area, 0.06 * area) << p.transpose();
    EXPECT_NEAR(right.area, area, 0.06 * area) << p.transpose();
    errors.max_left = std::max(errors.max_left, std::hypot(left.u - uv_left[0], left.v - uv_left[1]));
    errors.max_right = std::max(errors.max_right, std::hypot(right.u - uv_right[0], right.v - uv_right[1]));
    errors.max_row = std::max(errors.max_row, std::fabs(left.v - right.v));
  }
  return errors;
}

// Measured (docs/synthetic.md): street max 0.0xx px, indoor max 0.0xx px; the bound is 0.5 px.
TEST(SynthGeometryTest, StreetMarkersProjectWhereTheCalibrationSays) {
  const std::vector<Eigen::Vector3d> points = {{-1.5, 0.5, 7.0},  {0.8, -0.6, 9.5},  {-0.4, 0.2, 14.0},
                                               {1.1, 0.7, 18.0},  {-2.0, -1.2, 25.0}, {0.3, -0.1, 28.0},
                                               {-0.9, 0.9, 11.3}, {0.9, 0.6, 6.2}};
  const Errors e = CheckMarkers(SynthPreset::kStreet, 30, points);
  EXPECT_LT(e.max_left, 0.1);
  EXPECT_LT(e.max_right, 0.1);
  EXPECT_LT(e.max_row, 0.1);
  RecordProperty("max_left_px", std::to_string(e.max_left));
  std::printf("street marker errors: left %.4f right %.4f row %.4f px\n", e.max_left, e.max_right, e.max_row);
}

// The hard street's calibration error (docs/bias.md): the right image alone moves by the offset, so every
// disparity is that much smaller than f*b/z while the left image still obeys the calibration.
TEST(SynthGeometryTest, RightPrincipalPointOffsetMovesOnlyTheRightImage) {
  const std::vector<Eigen::Vector3d> points = {{-1.5, 0.5, 7.0}, {0.8, -0.6, 9.5}, {1.1, 0.7, 18.0}, {0.3, -0.1, 28.0}};
  const Errors e = CheckMarkers(SynthPreset::kStreet, 30, points, 0.5);
  EXPECT_LT(e.max_left, 0.1);
  EXPECT_LT(e.max_right, 0.1);  // against the moved prediction: 0.5 px off if the renderer ignored the offset
  EXPECT_LT(e.max_row, 0.1);
  std::printf("street marker errors with a 0.5 px right offset: left %.4f right %.4f row %.4f px\n", e.max_left,
              e.max_right, e.max_row);
}

TEST(SynthGeometryTest, IndoorMarkersProjectWhereTheCalibrationSays) {
  const std::vector<Eigen::Vector3d> points = {{-0.30, 0.10, 1.0}, {0.25, -0.15, 1.2}, {0.0, 0.2, 0.9},
                                               {0.35, 0.25, 1.3}, {-0.2, -0.25, 1.1}, {0.1, 0.0, 1.4}};
  const Errors e = CheckMarkers(SynthPreset::kIndoor, 25, points);
  EXPECT_LT(e.max_left, 0.1);
  EXPECT_LT(e.max_right, 0.1);
  EXPECT_LT(e.max_row, 0.1);
  std::printf("indoor marker errors: left %.4f right %.4f row %.4f px\n", e.max_left, e.max_right, e.max_row);
}

}  // namespace
}  // namespace cforb
