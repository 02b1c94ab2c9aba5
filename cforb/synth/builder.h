#pragma once
// Shared scaffolding of the street and indoor world builders (internal to cforb/synth).
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "cforb/io/trajectory_io.h"
#include "cforb/synth/scene.h"

namespace cforb::synth {

// What a builder hands to SyntheticWorld: geometry and camera poses in the builder's own map frame
// (x right, y down, z forward at the start), before re-anchoring at the first camera.
struct BuiltWorld {
  Scene scene;
  Trajectory map_from_cam;         // left camera, one per frame
  std::vector<double> frame_keys;  // per-frame street arc length for culling; empty: every primitive is a candidate
  double keys_behind = 0.0;        // candidates have key in [frame_key - keys_behind, frame_key + keys_ahead]
  double keys_ahead = 0.0;
};

BuiltWorld BuildStreet(int frames, int frame_step, uint32_t seed);
BuiltWorld BuildIndoor(int frames, int frame_step, uint32_t seed);

// How a surface samples a texture: texel coordinates advance along the world directions dir_s and dir_t.
struct Material {
  int texture = -1;      // -1: constant `offset`
  double texel_m = 0.01;
  float gain = 160.0f;
  float offset = 40.0f;
};

class SceneBuilder {
 public:
  SceneBuilder(Scene* scene, uint64_t seed) : scene_(scene), rng_(seed) {}

  std::mt19937_64& Rng() { return rng_; }
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }

  // A planar 3- or 4-gon whose visible side faces `toward` (vertex order is fixed up as needed). The texture
  // runs along dir_s / dir_t; `random_offset` shifts it by a random amount so surfaces sharing a texture differ.
  void AddPolygon(std::vector<Eigen::Vector3d> vertices, const Eigen::Vector3d& toward, const Material& material,
                  const Eigen::Vector3d& dir_s, const Eigen::Vector3d& dir_t, bool random_offset, double key,
                  int surface = -1);
  // A surface id for polygons that continue one texture seamlessly (pass it to AddPolygon); -1 there means a
  // fresh one.
  int NewSurface() { return next_surface_++; }
  // An upright box standing on `base_center` (map frame, y down), long side along the horizontal `forward`:
  // top and four sides (the bottom is never seen).
  void AddBox(const Eigen::Vector3d& base_center, const Eigen::Vector3d& forward, double length, double width,
              double height, const Material& material, double key);
  // A material with per-surface random brightness around gain/offset (+-spread relative).
  Material Vary(const Material& base, double spread);

 private:
  Scene* scene_;
  std::mt19937_64 rng_;
  int next_surface_ = 0;
};

// Rotation of a camera with heading `yaw` (from +z towards +x, about the map's down axis), then `pitch` (nose
// up positive, about the camera x) and `roll` (about the camera z).
Eigen::Matrix3d CameraRotation(double yaw, double pitch, double roll);

}  // namespace cforb::synth
