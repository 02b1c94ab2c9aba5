// The analytic Gauss-Newton Jacobian against central differences, the Ceres cost against GradientChecker and
// against the analytic residual, and the closed-form alignment.
#include "solvers/stereo_geometry.h"

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "solvers/stereo_reprojection_cost.h"
#include "tests/solvers/synthetic_stereo.h"

namespace cforb {
namespace {

using testing::KittiRig;

Eigen::Isometry3d RandomPose(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d omega = 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  Eigen::Matrix<double, 6, 1> delta;
  delta << omega, 0.1 * n(rng), 0.1 * n(rng), 1.0 + 0.1 * n(rng);
  return ApplyIncrement(delta, Eigen::Isometry3d::Identity()).inverse();
}

StereoCorrespondence RandomCorrespondence(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> xy(-10.0, 10.0), z(5.0, 50.0), uv(0.0, 400.0);
  StereoCorrespondence c;
  c.point_in_prev = Eigen::Vector3d(xy(rng), 0.2 * xy(rng), z(rng));
  c.left_in_cur = Eigen::Vector2d(uv(rng), uv(rng));
  c.right_in_cur = c.left_in_cur - Eigen::Vector2d(10.0, 0.0);
  return c;
}

TEST(StereoResidualTest, AnalyticJacobianMatchesCentralDifferences) {
  const StereoRig rig = KittiRig();
  std::mt19937_64 rng(7);
  double worst_relative = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d cur_from_prev = RandomPose(rng);
    const StereoCorrespondence c = RandomCorrespondence(rng);
    Vector4d r;
    Matrix46d analytic;
    ASSERT_TRUE(StereoResidual(rig, cur_from_prev, c, &r, &analytic));
    Matrix46d numeric;
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
      delta(k) = h;
      Vector4d plus, minus;
      ASSERT_TRUE(StereoResidual(rig, ApplyIncrement(delta, cur_from_prev), c, &plus));
      ASSERT_TRUE(StereoResidual(rig, ApplyIncrement(-delta, cur_from_prev), c, &minus));
      numeric.col(k) = (plus - minus) / (2.0 * h);
    }
    worst_relative = std::max(worst_relative, (analytic - numeric).norm() / analytic.norm());
  }
  // Central differences at h = 1e-6 on pixel-sized residuals carry ~1e-8 relative error; a wrong sign or term
  // in the Jacobian shows up as O(1).
  EXPECT_LT(worst_relative, 1e-6);
}

TEST(StereoResidualTest, PointBehindTheCameraIsRejected) {
  StereoCorrespondence c;
  c.point_in_prev = Eigen::Vector3d(0.0, 0.0, -5.0);
  Vector4d r;
  EXPECT_FALSE(StereoResidual(KittiRig(), Eigen::Isometry3d::Identity(), c, &r));
  EXPECT_TRUE(std::isinf(SquaredReprojectionError(KittiRig(), Eigen::Isometry3d::Identity(), c)));
}

TEST(StereoReprojectionCostTest, PassesGradientChecker) {
  const StereoRig rig = KittiRig();
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const StereoCorrespondence c = RandomCorrespondence(rng);
    std::unique_ptr<ceres::CostFunction> cost(StereoReprojectionCost::Create(rig, c.left_in_cur, c.right_in_cur));
    std::array<double, 7> pose = PoseToParameters(RandomPose(rng));
    Eigen::Vector3d point = c.point_in_prev;
    const std::vector<const double*> parameters = {pose.data(), point.data()};
    ceres::NumericDiffOptions numeric_options;
    // Checked in the tangent spaces the solvers use: the pose's (quaternion x translation) and the point's.
    const PoseManifold pose_manifold;
    const std::vector<const ceres::Manifold*> manifolds = {&pose_manifold, nullptr};
    ceres::GradientChecker checker(cost.get(), &manifolds, numeric_options);
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters.data(), 1e-7, &results)) << results.error_log;
  }
}

TEST(StereoReprojectionCostTest, AgreesWithTheAnalyticResidual) {
  const StereoRig rig = KittiRig();
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d cur_from_prev = RandomPose(rng);
    const StereoCorrespondence c = RandomCorrespondence(rng);
    const StereoReprojectionCost cost(rig, c.left_in_cur, c.right_in_cur);
    const std::array<double, 7> pose = PoseToParameters(cur_from_prev);
    Vector4d from_ceres, analytic;
    ASSERT_TRUE(cost(pose.data(), c.point_in_prev.data(), from_ceres.data()));
    ASSERT_TRUE(StereoResidual(rig, cur_from_prev, c, &analytic));
    EXPECT_LT((from_ceres - analytic).norm(), 1e-9);
  }
}

TEST(StereoReprojectionCostTest, RefusesPointsBehindTheCamera) {
  const StereoReprojectionCost cost(KittiRig(), Eigen::Vector2d(600, 180), Eigen::Vector2d(590, 180));
  const std::array<double, 7> identity = {0, 0, 0, 1, 0, 0, 0};
  const Eigen::Vector3d behind(0.0, 0.0, -3.0);
  Vector4d r;
  EXPECT_FALSE(cost(identity.data(), behind.data(), r.data()));
}

TEST(PoseParametersTest, RoundTrip) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Isometry3d pose = RandomPose(rng);
    const std::array<double, 7> p = PoseToParameters(pose);
    EXPECT_LT((ParametersToPose(p.data()).matrix() - pose.matrix()).norm(), 1e-12);
  }
}

TEST(AlignPointsTest, RecoversAnExactMotionAndRejectsCollinearPoints) {
  std::mt19937_64 rng(19);
  const Eigen::Isometry3d truth = RandomPose(rng);
  std::vector<Eigen::Vector3d> src, dst;
  for (int i = 0; i < 3; ++i) {
    src.push_back(RandomCorrespondence(rng).point_in_prev);
    dst.push_back(truth * src.back());
  }
  Eigen::Isometry3d estimate;
  ASSERT_TRUE(AlignPoints(src, dst, &estimate));
  EXPECT_LT((estimate.matrix() - truth.matrix()).norm(), 1e-9);

  const std::vector<Eigen::Vector3d> line = {{0, 0, 5}, {1, 0, 6}, {2, 0, 7}};
  EXPECT_TRUE(AreCollinear(line));
  EXPECT_FALSE(AlignPoints(line, line, &estimate));
}

TEST(TriangulateStereoTest, InvertsTheProjection) {
  const StereoRig rig = KittiRig();
  const Eigen::Vector3d point(2.0, -1.0, 20.0);
  Eigen::Vector2d left, right;
  ProjectStereo(rig, point.data(), left.data(), right.data());
  Eigen::Vector3d triangulated;
  ASSERT_TRUE(TriangulateStereo(rig, left, right, &triangulated));
  EXPECT_LT((triangulated - point).norm(), 1e-9);
  EXPECT_FALSE(TriangulateStereo(rig, left, left, &triangulated));  // zero disparity: at infinity
}

}  // namespace
}  // namespace cforb
