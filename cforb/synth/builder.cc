#include "cforb/synth/builder.h"

#include <algorithm>
#include <cmath>

namespace cforb::synth {

void SceneBuilder::AddPolygon(std::vector<Eigen::Vector3d> vertices, const Eigen::Vector3d& toward,
                              const Material& material, const Eigen::Vector3d& dir_s, const Eigen::Vector3d& dir_t,
                              bool random_offset, double key, int surface) {
  const Eigen::Vector3d normal = (vertices[1] - vertices[0]).cross(vertices[2] - vertices[0]);
  if (normal.dot(toward) < 0.0) std::reverse(vertices.begin(), vertices.end());
  Primitive prim = MakePolygon(vertices);
  prim.texture = material.texture;
  prim.texel_m = material.texel_m;
  prim.gain = material.gain;
  prim.offset = material.offset;
  prim.key = key;
  prim.surface = surface >= 0 ? surface : NewSurface();
  if (material.texture >= 0) {
    const int size = scene_->textures[material.texture]->Size();
    Eigen::Matrix<double, 2, 4> tex_from_world = Eigen::Matrix<double, 2, 4>::Zero();
    tex_from_world.block<1, 3>(0, 0) = dir_s.transpose() / material.texel_m;
    tex_from_world.block<1, 3>(1, 0) = dir_t.transpose() / material.texel_m;
    if (random_offset) {
      tex_from_world(0, 3) = Uniform(0.0, size);
      tex_from_world(1, 3) = Uniform(0.0, size);
    }
    SetWorldTexture(tex_from_world, size, &prim);
  }
  scene_->primitives.push_back(prim);
}

void SceneBuilder::AddBox(const Eigen::Vector3d& base_center, const Eigen::Vector3d& forward, double length,
                          double width, double height, const Material& material, double key) {
  const Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d f = forward.normalized() * (0.5 * length);
  const Eigen::Vector3d r = down.cross(forward).normalized() * (0.5 * width);
  const Eigen::Vector3d h = -down * height;
  const Eigen::Vector3d c = base_center;
  // Corners of the footprint, counter-clockwise seen from above.
  const Eigen::Vector3d p[4] = {c - f - r, c + f - r, c + f + r, c - f + r};
  const Eigen::Vector3d fd = forward.normalized(), rd = r.normalized();
  AddPolygon({p[0] + h, p[1] + h, p[2] + h, p[3] + h}, -down, material, fd, rd, true, key);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d& a = p[i];
    const Eigen::Vector3d& b = p[(i + 1) % 4];
    const Eigen::Vector3d mid = 0.5 * (a + b) - c;
    AddPolygon({a, b, b + h, a + h}, mid, material, (b - a).normalized(), down, true, key);
  }
}

Material SceneBuilder::Vary(const Material& base, double spread) {
  Material m = base;
  m.gain = static_cast<float>(base.gain * Uniform(1.0 - spread, 1.0 + spread));
  m.offset = static_cast<float>(base.offset * Uniform(1.0 - spread, 1.0 + spread));
  return m;
}

Eigen::Matrix3d CameraRotation(double yaw, double pitch, double roll) {
  // A positive rotation about +x turns +z towards -y, which is up in the y-down frame: nose up.
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

}  // namespace cforb::synth
