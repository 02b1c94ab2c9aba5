// StereoReprojectionAnalyticCost against the autodiff StereoReprojectionCost it replaces in SlidingWindowBA: the
// same residuals and Jacobians (7-d quaternion pose and 3-d point) to 1e-9, for unit and non-unit quaternions.
#include "solvers/stereo_reprojection_cost.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <random>

#include "solvers/stereo_geometry.h"

namespace cforb {
namespace {

StereoRig KittiLikeRig() { return StereoRig{718.856, 607.1928, 185.2157, 0.5372}; }

// Evaluates `cost` at (pose, point): residuals and the row-major 4x7 and 4x3 Jacobians.
bool EvaluateCost(const ceres::CostFunction& cost, const double* pose, const double* point, double* residuals,
                  double* d_pose, double* d_point) {
  const double* parameters[2] = {pose, point};
  double* jacobians[2] = {d_pose, d_point};
  return cost.Evaluate(parameters, residuals, jacobians);
}

TEST(StereoReprojectionAnalyticCostTest, MatchesAutodiffResidualsAndJacobians) {
  const StereoRig rig = KittiLikeRig();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // A pose near a driving camera's and a point 3-60 m in front of it; every fourth quaternion scaled off the
    // unit sphere as a trust-region candidate can be before the manifold's Plus normalises it.
    const Eigen::Quaterniond rotation =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * unit(rng), Eigen::Vector3d(unit(rng), unit(rng), 1.0).normalized()));
    const Eigen::Isometry3d cam_from_world = Eigen::Translation3d(unit(rng), unit(rng), 5.0 * unit(rng)) * rotation;
    std::array<double, 7> pose = PoseToParameters(cam_from_world);
    if (trial % 4 == 3) {
      for (int k = 0; k < 4; ++k) pose[k] *= 1.0 + 0.05 * unit(rng);
    }
    const Eigen::Vector3d in_cam(10.0 * unit(rng), 2.0 * unit(rng), 31.5 + 28.5 * unit(rng));
    const Eigen::Vector3d point = cam_from_world.inverse() * in_cam;
    const Eigen::Vector2d left(600.0 + 300.0 * unit(rng), 180.0 + 100.0 * unit(rng));
    const Eigen::Vector2d right(left.x() - 20.0 - 10.0 * unit(rng), left.y() + unit(rng));

    const std::unique_ptr<ceres::CostFunction> autodiff(StereoReprojectionCost::Create(rig, left, right));
    const std::unique_ptr<ceres::CostFunction> analytic(StereoReprojectionAnalyticCost::Create(rig, left, right));
    ASSERT_EQ(analytic->num_residuals(), 4);
    ASSERT_EQ(analytic->parameter_block_sizes(), autodiff->parameter_block_sizes());
    double r_auto[4], r_ana[4], jp_auto[28], jp_ana[28], jx_auto[12], jx_ana[12];
    const bool ok_auto = EvaluateCost(*autodiff, pose.data(), point.data(), r_auto, jp_auto, jx_auto);
    const bool ok_ana = EvaluateCost(*analytic, pose.data(), point.data(), r_ana, jp_ana, jx_ana);
    ASSERT_EQ(ok_auto, ok_ana);
    if (!ok_auto) continue;
    ++compared;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(r_ana[i], r_auto[i], 1e-9 * (1.0 + std::abs(r_auto[i])));
    for (int i = 0; i < 28; ++i) EXPECT_NEAR(jp_ana[i], jp_auto[i], 1e-9 * (1.0 + std::abs(jp_auto[i]))) << i;
    for (int i = 0; i < 12; ++i) EXPECT_NEAR(jx_ana[i], jx_auto[i], 1e-9 * (1.0 + std::abs(jx_auto[i]))) << i;
    // Residuals only (no Jacobians requested) are the same numbers.
    double r_only[4];
    const double* parameters[2] = {pose.data(), point.data()};
    ASSERT_TRUE(analytic->Evaluate(parameters, r_only, nullptr));
    for (int i = 0; i < 4; ++i) EXPECT_EQ(r_only[i], r_ana[i]);
  }
  EXPECT_GE(compared, 190);
}

TEST(StereoReprojectionAnalyticCostTest, RefusesPointsBehindTheCamera) {
  const StereoRig rig = KittiLikeRig();
  const std::array<double, 7> pose = PoseToParameters(Eigen::Isometry3d::Identity());
  const double point[3] = {1.0, 0.5, -4.0};
  const std::unique_ptr<ceres::CostFunction> analytic(
      StereoReprojectionAnalyticCost::Create(rig, Eigen::Vector2d(600, 180), Eigen::Vector2d(580, 180)));
  double residuals[4], d_pose[28], d_point[12];
  EXPECT_FALSE(EvaluateCost(*analytic, pose.data(), point, residuals, d_pose, d_point));
}

// The fixed-point cost of CeresRansac gives the two-block cost's residuals and pose Jacobian to the bit.
TEST(StereoReprojectionPoseCostTest, IsTheTwoBlockCostWithThePointFixed) {
  const StereoRig rig = KittiLikeRig();
  const Eigen::Isometry3d cur_from_prev =
      Eigen::Translation3d(0.02, -0.01, -1.1) * Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.1, 1.0, 0.05).normalized());
  const std::array<double, 7> pose = PoseToParameters(cur_from_prev);
  const Eigen::Vector3d point(-3.0, 1.2, 17.0);
  const Eigen::Vector2d left(470.3, 240.8), right(449.1, 240.8);
  const std::unique_ptr<ceres::CostFunction> both(StereoReprojectionCost::Create(rig, left, right));
  const std::unique_ptr<ceres::CostFunction> fixed(StereoReprojectionPoseCost::Create(rig, point, left, right));
  ASSERT_EQ(fixed->parameter_block_sizes(), std::vector<int32_t>{7});
  double r_both[4], r_fixed[4], jp_both[28], jp_fixed[28], jx[12];
  ASSERT_TRUE(EvaluateCost(*both, pose.data(), point.data(), r_both, jp_both, jx));
  const double* parameters[1] = {pose.data()};
  double* jacobians[1] = {jp_fixed};
  ASSERT_TRUE(fixed->Evaluate(parameters, r_fixed, jacobians));
  for (int i = 0; i < 4; ++i) EXPECT_EQ(r_fixed[i], r_both[i]) << i;
  for (int i = 0; i < 28; ++i) EXPECT_EQ(jp_fixed[i], jp_both[i]) << i;
  EXPECT_GT(std::abs(r_both[0]) + std::abs(r_both[2]), 1.0);  // a real residual, not an exact observation
}

}  // namespace
}  // namespace cforb
