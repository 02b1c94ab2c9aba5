#include "solvers/stereo_geometry.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace cforb {

bool TriangulateStereo(const StereoRig& rig, const Eigen::Vector2d& left, const Eigen::Vector2d& right,
                       Eigen::Vector3d* point_in_left) {
  const double disparity = left.x() - right.x();
  if (!(disparity > 0.0) || !left.allFinite() || !right.allFinite()) return false;
  const double z = rig.f * rig.baseline / disparity;
  // Average the two rows: rectified pairs differ in v only by noise.
  const double v = 0.5 * (left.y() + right.y());
  *point_in_left = Eigen::Vector3d((left.x() - rig.cu) * z / rig.f, (v - rig.cv) * z / rig.f, z);
  return true;
}

bool StereoResidual(const StereoRig& rig, const Eigen::Isometry3d& cur_from_prev, const StereoCorrespondence& c,
                    Vector4d* residual, Matrix46d* jacobian) {
  const Eigen::Vector3d p = cur_from_prev * c.point_in_prev;
  if (!(p.z() > 0.0)) return false;
  const double inv_z = 1.0 / p.z();
  const double x = p.x() * inv_z, y = p.y() * inv_z, xr = (p.x() - rig.baseline) * inv_z;
  *residual << rig.f * x + rig.cu - c.left_in_cur.x(), rig.f * y + rig.cv - c.left_in_cur.y(),
      rig.f * xr + rig.cu - c.right_in_cur.x(), rig.f * y + rig.cv - c.right_in_cur.y();
  if (jacobian != nullptr) {
    // d(u,v)/dp of the pinhole, then dp/d[omega, v] = [-[p]_x, I].
    Eigen::Matrix<double, 4, 3> d_uv_d_p;
    d_uv_d_p << rig.f * inv_z, 0.0, -rig.f * x * inv_z,  //
        0.0, rig.f * inv_z, -rig.f * y * inv_z,          //
        rig.f * inv_z, 0.0, -rig.f * xr * inv_z,         //
        0.0, rig.f * inv_z, -rig.f * y * inv_z;
    Eigen::Matrix3d minus_p_hat;
    minus_p_hat << 0.0, p.z(), -p.y(),  //
        -p.z(), 0.0, p.x(),             //
        p.y(), -p.x(), 0.0;
    jacobian->leftCols<3>() = d_uv_d_p * minus_p_hat;
    jacobian->rightCols<3>() = d_uv_d_p;
  }
  return true;
}

double SquaredReprojectionError(const StereoRig& rig, const Eigen::Isometry3d& cur_from_prev,
                                const StereoCorrespondence& c) {
  Vector4d r;
  if (!StereoResidual(rig, cur_from_prev, c, &r)) return std::numeric_limits<double>::infinity();
  return r.squaredNorm();
}

Eigen::Isometry3d ApplyIncrement(const Eigen::Matrix<double, 6, 1>& delta, const Eigen::Isometry3d& cur_from_prev) {
  const Eigen::Vector3d omega = delta.head<3>();
  const double angle = omega.norm();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  if (angle > 0.0) rotation = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
  Eigen::Isometry3d increment = Eigen::Isometry3d::Identity();
  increment.linear() = rotation;
  increment.translation() = delta.tail<3>();
  return increment * cur_from_prev;
}

bool AlignPoints(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst,
                 Eigen::Isometry3d* dst_from_src) {
  if (src.size() < 3 || src.size() != dst.size() || AreCollinear(src) || AreCollinear(dst)) return false;
  Eigen::Vector3d src_mean = Eigen::Vector3d::Zero(), dst_mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) {
    src_mean += src[i];
    dst_mean += dst[i];
  }
  src_mean /= static_cast<double>(src.size());
  dst_mean /= static_cast<double>(dst.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < src.size(); ++i) covariance += (dst[i] - dst_mean) * (src[i] - src_mean).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // Umeyama (1991), eq. 39-40: flip the last axis when the best orthogonal matrix is a reflection.
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) s(2, 2) = -1.0;
  dst_from_src->setIdentity();
  dst_from_src->linear() = svd.matrixU() * s * svd.matrixV().transpose();
  dst_from_src->translation() = dst_mean - dst_from_src->linear() * src_mean;
  return IsFinite(*dst_from_src);
}

bool AreCollinear(const std::vector<Eigen::Vector3d>& points, double ratio) {
  if (points.size() < 3) return true;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - mean) * (p - mean).transpose();
  if (!scatter.allFinite()) return true;
  const Eigen::Vector3d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();
  // Eigenvalues of the scatter are squared singular values; ascending order.
  return !(std::sqrt(std::max(eigenvalues(1), 0.0)) > ratio * std::sqrt(std::max(eigenvalues(2), 0.0)));
}

std::array<double, 7> PoseToParameters(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.rotation());
  const Eigen::Vector3d t = pose.translation();
  return {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()};
}

Eigen::Isometry3d ParametersToPose(const double* parameters) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Normalised: the manifold keeps the norm at 1 only up to rounding.
  pose.linear() =
      Eigen::Quaterniond(parameters[3], parameters[0], parameters[1], parameters[2]).normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(parameters[4], parameters[5], parameters[6]);
  return pose;
}

bool IsFinite(const Eigen::Isometry3d& pose) { return pose.matrix().allFinite(); }

}  // namespace cforb
