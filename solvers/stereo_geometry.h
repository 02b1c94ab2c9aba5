#pragma once
// Small geometric helpers shared by the pose solvers: stereo triangulation, the analytic stereo reprojection
// residual with its Jacobian, the closed-form 3-D/3-D alignment, pose <-> parameter-vector conversion.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "solvers/correspondence.h"
#include "solvers/stereo_rig.h"

namespace cforb {

using Vector4d = Eigen::Matrix<double, 4, 1>;
using Matrix46d = Eigen::Matrix<double, 4, 6>;

// [v]_x, the cross-product matrix: [v]_x w = v x w.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// d (u_l, v, u_r) / d point_in_cam of the rectified stereo projection: the three distinct rows of the Jacobian of
// the 4-vector reprojection residual (its v_r row is the v_l row). For StereoReprojectionAnalyticCost and the
// window's solver, which differentiate the same residual.
inline Eigen::Matrix3d StereoProjectionRows(const StereoRig& rig, const Eigen::Vector3d& point_in_cam) {
  const double inv_z = 1.0 / point_in_cam.z();
  const double fz = rig.f * inv_z;
  Eigen::Matrix3d rows;
  rows << fz, 0.0, -fz * point_in_cam.x() * inv_z,  //
      0.0, fz, -fz * point_in_cam.y() * inv_z,      //
      fz, 0.0, -fz * (point_in_cam.x() - rig.baseline) * inv_z;
  return rows;
}

// Point in the left camera from a rectified stereo observation; false when the disparity is not positive
// (the point would be at infinity or behind the rig).
bool TriangulateStereo(const StereoRig& rig, const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                       Eigen::Vector3d* point_in_left);

// Residual (predicted - observed) of (u_l, v_l, u_r, v_r) of `point_in_prev` seen through `cur_from_prev`.
// With `jacobian`, also d residual / d [omega, v] for the left-multiplied increment
// cur_from_prev <- (exp(omega), v) * cur_from_prev, i.e. point_in_cur <- exp(omega) * point_in_cur + v.
// False when the point is not in front of the current camera (then the outputs are unset).
bool StereoResidual(const StereoRig& rig, const Eigen::Isometry3d& cur_from_prev, const StereoCorrespondence& c,
                    Vector4d* residual, Matrix46d* jacobian = nullptr);

// Definition 1 of the paper: (x_l - pi_l)^2 + (x_r - pi_r)^2, +inf when the point is behind the current camera.
double SquaredReprojectionError(const StereoRig& rig, const Eigen::Isometry3d& cur_from_prev,
                                const StereoCorrespondence& c);

// Applies the increment of StereoResidual's Jacobian.
Eigen::Isometry3d ApplyIncrement(const Eigen::Matrix<double, 6, 1>& delta, const Eigen::Isometry3d& cur_from_prev);

// Rigid `dst_from_src` minimising sum |dst_i - T src_i|^2 (Horn / Umeyama without scale); false when the points
// do not fix a rotation (fewer than 3, or collinear).
bool AlignPoints(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                 Eigen::Isometry3d* dst_from_src);

// True when the points span less than a plane's worth of directions: the second singular value of the centred
// points is below `ratio` times the first (ratio 1e-3 ~ points within 0.06 deg of a line).
bool AreCollinear(const std::vector<Eigen::Vector3d>& points, double ratio = 1e-3);

// Pose as the 7 parameters the Ceres costs use: [unit quaternion x, y, z, w, translation (3)].
std::array<double, 7> PoseToParameters(const Eigen::Isometry3d& pose);
Eigen::Isometry3d ParametersToPose(const double* parameters);

bool IsFinite(const Eigen::Isometry3d& pose);

}  // namespace cforb
