#pragma once
// The synthetic world's geometry and its ray caster (internal to cforb/synth).
//
// A scene is a list of planar convex polygons (triangles, rectangles, discs) with textures. Rendering is a
// z-buffer over exact per-pixel ray-plane intersections: for every primitive whose clipped screen bounding box
// covers a pixel centre, the ray through that centre is intersected with the plane, tested against the
// outline, and kept if nearest. A second pass re-samples only the pixels on a primitive boundary with 3x3
// sub-pixel rays (edge anti-aliasing); texture lookups are trilinear in a mip pyramid (texture anti-aliasing).
// Because every pixel is a ray through its centre (u, v) of K^-1 [u v 1]^T, the images obey the calibration
// exactly.
#include <array>
#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "cforb/synth/texture.h"

namespace cforb::synth {

struct Primitive {
  // Plane frame in the world: point = origin + x * axis_x + y * axis_y; normal = axis_x x axis_y faces the viewer.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_x = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_y = Eigen::Vector3d::UnitY();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // Outline: inside when a*x + b*y + c >= 0 for every edge (convex, counter-clockwise in (x, y)), or, for a
  // disc, x^2 + y^2 <= disc_radius^2.
  int num_edges = 0;
  std::array<Eigen::Vector3d, 4> edges;
  double disc_radius = 0.0;
  // World corners enclosing the outline, for the screen bounding box.
  int num_corners = 0;
  std::array<Eigen::Vector3d, 4> corners;
  // Level-0 texel coordinates (s, t) = tex_from_plane * (x, y, 1).
  Eigen::Matrix<double, 2, 3> tex_from_plane = Eigen::Matrix<double, 2, 3>::Zero();
  int texture = -1;        // index into Scene::textures, -1 for a constant
  double texel_m = 0.01;   // metres per level-0 texel, sets the mip level
  float gain = 1.0f;       // radiance = offset + gain * texture value (grey levels)
  float offset = 0.0f;
  bool two_sided = false;
  // Primitives of one surface share a continuous texture (a road strip's triangles): their common edges need
  // no anti-aliasing. Unique per primitive otherwise.
  int surface = 0;
  double key = 0.0;        // street arc length of the primitive's start, for per-frame culling
};

// Builds a primitive from 3 or 4 coplanar world vertices, counter-clockwise as seen from the visible side.
Primitive MakePolygon(const std::vector<Eigen::Vector3d>& vertices);
// A disc of `radius` around `center` facing `normal`.
Primitive MakeDisc(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius);
// Sets tex_from_plane so that texel coordinates are an affine function of the world point,
// (s, t) = tex_from_world * (X, 1), reduced modulo the texture size for float precision.
void SetWorldTexture(const Eigen::Matrix<double, 2, 4>& tex_from_world, int texture_size, Primitive* prim);
// Moves the primitive by the rigid transform (geometry only; the texture mapping lives in plane coordinates).
void TransformPrimitive(const Eigen::Isometry3d& b_from_a, Primitive* prim);

struct Scene {
  std::vector<Primitive> primitives;
  std::vector<std::shared_ptr<const MipTexture>> textures;
  Eigen::Vector3d up_in_world = -Eigen::Vector3d::UnitY();  // for the sky gradient
  float sky_horizon = 200.0f;  // sky radiance at the horizon and its increase towards the zenith
  float sky_zenith_gain = 40.0f;
};

struct PinholeView {
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  double f = 0, cu = 0, cv = 0;
  int width = 0, height = 0;
};

// Renders the radiance (grey levels, float) seen by `view`, using only the primitives listed in `candidates`
// (all when empty is not allowed: pass every index explicitly).
void RenderRadiance(const Scene& scene, const std::vector<int>& candidates, const PinholeView& view,
                    cv::Mat1f* radiance);
// Camera z-depth in metres of the nearest surface through each pixel centre, 0 for the sky.
void RenderDepth(const Scene& scene, const std::vector<int>& candidates, const PinholeView& view, cv::Mat1f* depth);

}  // namespace cforb::synth
