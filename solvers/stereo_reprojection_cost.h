#pragma once
// The stereo reprojection cost of CeresRansac (pose = cur_from_prev, point = point_in_prev, a parameter only with
// refine_points; StereoReprojectionPoseCost holds it fixed), autodiff, and its analytic twin for SlidingWindowBA (pose = cam_from_world, point =
// point_in_world): 4 residuals (u_l, v_l, u_r, v_r) in pixels, predicted minus observed.
#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold.h>
#include <ceres/problem.h>
#include <ceres/product_manifold.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "solvers/stereo_geometry.h"
#include "solvers/stereo_rig.h"

namespace cforb {

class StereoReprojectionCost {
 public:
  static constexpr int kNumResiduals = 4;
  // [quaternion x, y, z, w (Eigen's order), translation (3)], see PoseToParameters(); its manifold is PoseManifold.
  // A unit quaternion rotates with products only, no trigonometry per residual as angle-axis would need: the
  // window BA evaluates thousands of these per iteration.
  static constexpr int kPoseSize = 7;
  static constexpr int kPointSize = 3;

  StereoReprojectionCost(const StereoRig& rig, const Eigen::Vector2d& left, const Eigen::Vector2d& right)
      : rig_(rig), left_(left), right_(right) {}

  template <typename T>
  bool operator()(const T* cam_from_world, const T* point_in_world, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> rotation(cam_from_world);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> translation(cam_from_world + 4);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> point(point_in_world);
    const Eigen::Matrix<T, 3, 1> in_cam = rotation * point + translation;
    const T point_in_cam[3] = {in_cam[0], in_cam[1], in_cam[2]};
    // Behind the camera the projection flips sign; reject the step instead of following it.
    if (!(point_in_cam[2] > T(0.0))) return false;
    T uv_left[2], uv_right[2];
    ProjectStereo(rig_, point_in_cam, uv_left, uv_right);
    residuals[0] = uv_left[0] - T(left_.x());
    residuals[1] = uv_left[1] - T(left_.y());
    residuals[2] = uv_right[0] - T(right_.x());
    residuals[3] = uv_right[1] - T(right_.y());
    return true;
  }

  static ceres::CostFunction* Create(const StereoRig& rig, const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
    return new ceres::AutoDiffCostFunction<StereoReprojectionCost, kNumResiduals, kPoseSize, kPointSize>(
        new StereoReprojectionCost(rig, left, right));
  }

 private:
  StereoRig rig_;
  Eigen::Vector2d left_;
  Eigen::Vector2d right_;
};

// StereoReprojectionCost with the point held fixed (CeresRansac's inliers, unless refine_points): the pose is the
// only parameter block, so the jets are 7 wide instead of 10 and Ceres keeps one parameter block instead of one
// constant block per point. The pose Jacobian is the same arithmetic, so the results are the same to the bit.
class StereoReprojectionPoseCost {
 public:
  StereoReprojectionPoseCost(const StereoRig& rig, const Eigen::Vector3d& point, const Eigen::Vector2d& left,
                             const Eigen::Vector2d& right)
      : cost_(rig, left, right), point_(point) {}

  template <typename T>
  bool operator()(const T* cam_from_world, T* residuals) const {
    const T point[3] = {T(point_.x()), T(point_.y()), T(point_.z())};
    return cost_(cam_from_world, point, residuals);
  }

  static ceres::CostFunction* Create(const StereoRig& rig, const Eigen::Vector3d& point, const Eigen::Vector2d& left,
                                     const Eigen::Vector2d& right) {
    return new ceres::AutoDiffCostFunction<StereoReprojectionPoseCost, StereoReprojectionCost::kNumResiduals,
                                           StereoReprojectionCost::kPoseSize>(
        new StereoReprojectionPoseCost(rig, point, left, right));
  }

 private:
  StereoReprojectionCost cost_;
  Eigen::Vector3d point_;
};

// The same residual as StereoReprojectionCost<4, 7, 3> with hand-written Jacobians, for SlidingWindowBA, which
// evaluates thousands of these per iteration (autodiff with 10-wide jets was about a seventh of a window's
// instructions). It differentiates exactly the formula Eigen's quaternion * vector evaluates,
//   p_cam = p + 2 w (u x p) + 2 u x (u x p) + t,   q = (u, w),
// which is what autodiff differentiates too, so the Jacobians agree with it to rounding for any quaternion, unit
// or not (stereo_reprojection_cost_test checks 1e-9).
class StereoReprojectionAnalyticCost : public ceres::SizedCostFunction<4, 7, 3> {
 public:
  StereoReprojectionAnalyticCost(const StereoRig& rig, const Eigen::Vector2d& left, const Eigen::Vector2d& right)
      : rig_(rig), left_(left), right_(right) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* q = parameters[0];
    const Eigen::Vector3d u(q[0], q[1], q[2]);
    const double w = q[3];
    const Eigen::Vector3d t(q[4], q[5], q[6]);
    const Eigen::Vector3d p(parameters[1][0], parameters[1][1], parameters[1][2]);
    const Eigen::Vector3d c = u.cross(p);
    const Eigen::Vector3d uc = u.cross(c);
    const Eigen::Vector3d x = p + 2.0 * (w * c + uc) + t;  // the point in the camera
    if (!(x.z() > 0.0)) return false;
    const double inv_z = 1.0 / x.z();
    const double fz = rig_.f * inv_z;
    residuals[0] = fz * x.x() + rig_.cu - left_.x();
    residuals[1] = fz * x.y() + rig_.cv - left_.y();
    residuals[2] = fz * (x.x() - rig_.baseline) + rig_.cu - right_.x();
    residuals[3] = fz * x.y() + rig_.cv - right_.y();
    if (jacobians == nullptr) return true;
    const Eigen::Matrix3d d_proj = StereoProjectionRows(rig_, x);
    if (jacobians[0] != nullptr) {
      // d x / d u = 2 w d(u x p)/du + 2 d(u x c)/du = -2 w [p]x - 2 [c]x - 2 [u]x [p]x;  d x / d w = 2 c;  d x / dt = I.
      Eigen::Matrix<double, 3, 7> d_pose;
      d_pose.leftCols<3>() = -2.0 * (w * Skew(p) + Skew(c) + Skew(u) * Skew(p));
      d_pose.col(3) = 2.0 * c;
      d_pose.rightCols<3>().setIdentity();
      WriteRows<7>(d_proj * d_pose, jacobians[0]);
    }
    if (jacobians[1] != nullptr) {
      // d x / d p = I + 2 w [u]x + 2 [u]x [u]x (the rotation matrix when q is a unit quaternion).
      const Eigen::Matrix3d su = Skew(u);
      const Eigen::Matrix3d d_point = Eigen::Matrix3d::Identity() + 2.0 * (w * su + su * su);
      WriteRows<3>(d_proj * d_point, jacobians[1]);
    }
    return true;
  }

  static ceres::CostFunction* Create(const StereoRig& rig, const Eigen::Vector2d& left, const Eigen::Vector2d& right) {
    return new StereoReprojectionAnalyticCost(rig, left, right);
  }

 private:
  // Row-major 4 x kCols: the rows u_l, v, u_r, and v again (v_r = v_l).
  template <int kCols>
  static void WriteRows(const Eigen::Matrix<double, 3, kCols>& rows, double* out) {
    for (int j = 0; j < kCols; ++j) {
      out[j] = rows(0, j);
      out[kCols + j] = rows(1, j);
      out[2 * kCols + j] = rows(2, j);
      out[3 * kCols + j] = rows(1, j);
    }
  }

  StereoRig rig_;
  Eigen::Vector2d left_;
  Eigen::Vector2d right_;
};

// Options of a problem whose loss and manifold objects live on the caller's stack (one Huber and one PoseManifold
// shared by every block): Ceres must not delete them.
inline ceres::Problem::Options BorrowedLossAndManifold() {
  ceres::Problem::Options options;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

// The manifold of the 7-d pose block: unit quaternion x translation.
using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;

}  // namespace cforb
