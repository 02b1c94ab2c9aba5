#pragma once
// The rectified stereo rig every solver works with: both cameras share f, cu, cv; the right camera sits
// `baseline` metres along +x of the left one (KITTI's cam0/cam1 convention: x right, y down, z forward).
#include <cmath>

namespace cforb {

struct StereoRig {
  double f = 0.0;         // focal length, pixels
  double cu = 0.0;        // principal point, pixels
  double cv = 0.0;
  double baseline = 0.0;  // metres, > 0

  bool IsValid() const {
    return std::isfinite(f) && std::isfinite(cu) && std::isfinite(cv) && std::isfinite(baseline) && f > 0.0 &&
           baseline > 0.0;
  }
};

// Pinhole projection of a point given in the left camera into the left and right images. Templated so the
// Ceres autodiff costs and the analytic solvers share one formula.
template <typename T>
inline void ProjectStereo(const StereoRig& rig, const T* point_in_left, T* uv_left, T* uv_right) {
  const T inv_z = T(1.0) / point_in_left[2];
  uv_left[0] = T(rig.f) * point_in_left[0] * inv_z + T(rig.cu);
  uv_left[1] = T(rig.f) * point_in_left[1] * inv_z + T(rig.cv);
  uv_right[0] = T(rig.f) * (point_in_left[0] - T(rig.baseline)) * inv_z + T(rig.cu);
  uv_right[1] = uv_left[1];
}

}  // namespace cforb
